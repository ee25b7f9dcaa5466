// Subcommands of the `hanim` executable. Each returns the process exit status:
// 0 success, 1 the input did not load / the work failed, 2 bad usage.
#pragma once

namespace hanim::cli {

int parse_command(int argc, char** argv);    // argv[0] is "parse"
int motion_command(int argc, char** argv);   // argv[0] is "motion"
int eval_command(int argc, char** argv);     // argv[0] is "eval"
int encode_command(int argc, char** argv);   // argv[0] is "encode"
int decode_command(int argc, char** argv);   // argv[0] is "decode"
int inspect_command(int argc, char** argv);  // argv[0] is "inspect"
int serve_command(int argc, char** argv);    // argv[0] is "serve"
int play_command(int argc, char** argv);     // argv[0] is "play"
int pack_command(int argc, char** argv);     // argv[0] is "pack"
int plan_command(int argc, char** argv);     // argv[0] is "plan"

}  // namespace hanim::cli
