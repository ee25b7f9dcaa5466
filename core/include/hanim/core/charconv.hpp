// std::from_chars and std::to_chars for float and double, the same on every standard library.
// emscripten 3.1.6's libc++ has only the integer overloads (the floating-point ones are deleted),
// so the libraries read numbers with fast_float and write them with fmt (both header-only, used
// inside hanim::core only), behind these four functions that keep libstdc++'s exact results.
#pragma once

#include <charconv>

namespace hanim::core {

// As std::from_chars(first, last, value) with chars_format::general: no leading '+', no hex,
// "inf"/"infinity"/"nan"/"nan(...)" read as such; locale-independent. A value too large or too
// small for the type (it would round to infinity, or to zero from nonzero digits) gives
// errc::result_out_of_range with `ptr` past the number, as libstdc++ does; on any error `value`
// is left unchanged. Never throws or allocates.
std::from_chars_result from_chars(const char* first, const char* last, float& value) noexcept;
std::from_chars_result from_chars(const char* first, const char* last, double& value) noexcept;

// As std::to_chars(first, last, value): the shortest text that reads back to the same bits,
// fixed or scientific (whichever is shorter, fixed on a tie; exponent "e+20", "e-05"), exact
// digits for an integer in fixed form, "inf", "-inf", "nan", "-nan". errc::value_too_large (and
// ptr == last) when [first, last) cannot hold it; 32 bytes always can. Never throws.
std::to_chars_result to_chars(char* first, char* last, float value) noexcept;
std::to_chars_result to_chars(char* first, char* last, double value) noexcept;

}  // namespace hanim::core
