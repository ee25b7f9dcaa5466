# Writes OUTPUT, a C++ file defining hanim::runtime::detail::kPrelude as the text of INPUT.
file(READ ${INPUT} text)
file(WRITE ${OUTPUT}.new "// Generated from src/prelude.js by embed_prelude.cmake: do not edit.\n"
  "#include <string_view>\nnamespace hanim::runtime::detail {\n"
  "extern const std::string_view kPrelude;\n"
  "const std::string_view kPrelude = R\"hanimjs(${text})hanimjs\";\n}\n")
file(COPY_FILE ${OUTPUT}.new ${OUTPUT} ONLY_IF_DIFFERENT)
