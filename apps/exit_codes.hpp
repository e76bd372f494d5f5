#pragma once
/// The `rdea` command's exit codes (docs/cli.md): 0 success, 1 runtime error, 2 bad input or
/// usage, 3 study finished but every sample failed, 4 stopped by failure_policy 'abort',
/// 130 interrupted (resume with --resume).

namespace rdea::app {

enum ExitCode : int { ok = 0, runtime_error = 1, bad_input = 2, all_failed = 3, aborted = 4, interrupted = 130 };

}  // namespace rdea::app
