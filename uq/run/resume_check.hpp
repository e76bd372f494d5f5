#pragma once
/// Whether an output directory may take a run of a study (uq/run/runner.hpp): a new study needs a
/// directory without a journal or results; --resume needs the journal of the same study, a
/// sample count its sampler and fields can extend to, and no finished samples beyond the count.
/// Everything that can reject the run happens here, before the journal is created, so a study
/// that cannot start leaves the directory as it was.

#include <cstddef>
#include <filesystem>
#include <optional>
#include <stdexcept>

#include "uq/store/journal.hpp"
#include "uq/study/study.hpp"

namespace rdea::uq {

/// Output directory already holds a study and --resume was not given, or the study to resume
/// differs from the one given: the CLI maps it to exit code 2 like other bad input.
class OutputDirError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// The resolved study without the keys that may change between runs of the same study
/// (description, execution, output, sampler sample count): what --resume compares.
nlohmann::json study_identity(const nlohmann::json& resolved);

/// The journal to resume (none for a new study); throws OutputDirError naming why the directory
/// cannot take the run.
std::optional<JournalContents> check_output_dir(const Study& study, const std::filesystem::path& dir, bool resume);

}  // namespace rdea::uq
