#pragma once
/// Thin RAII adapter over the HDF5 C library: the only file that includes hdf5.h. HDF5 errors
/// become std::runtime_error carrying HDF5's own message; the automatic error printing is off.

#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <vector>

namespace rdea::uq {

class Hdf5File {
 public:
  /// create_truncate: a new file at `path`, replacing (not writing into) what is there; never
  /// follows a symbolic link at `path`.
  enum class Mode { create_truncate, read_only };
  Hdf5File(const std::filesystem::path& path, Mode mode);
  ~Hdf5File();
  Hdf5File(const Hdf5File&) = delete;
  Hdf5File& operator=(const Hdf5File&) = delete;

  /// Writes what HDF5 still holds (metadata, the chunk cache) and closes the file; throws if any
  /// of it fails, e.g. on a full disk. A writer must call it: the destructor closes silently.
  void close();

  /// Creates a group (and its parents): "/outputs".
  void create_group(const std::string& path);

  void write(const std::string& path, const std::vector<double>& values);
  void write(const std::string& path, const std::vector<std::uint64_t>& values);
  void write(const std::string& path, const std::vector<std::uint32_t>& values);
  void write(const std::string& path, const std::vector<std::int8_t>& values);
  void write(const std::string& path, const std::vector<std::string>& values);
  /// A rows × cols row-major matrix of doubles.
  void write_matrix(const std::string& path, const std::vector<double>& values, std::size_t rows,
                    std::size_t cols);

  /// A rows × cols matrix of doubles written one row at a time, so it is never whole in memory;
  /// what is never written reads as NaN. Same storage as write_matrix.
  class Rows {
   public:
    ~Rows();
    Rows(Rows&& other) noexcept;
    Rows(const Rows&) = delete;
    Rows& operator=(const Rows&) = delete;
    Rows& operator=(Rows&&) = delete;
    /// Row `row` from column 0 (at most cols values).
    void write(std::size_t row, std::span<const double> values);

   private:
    friend class Hdf5File;
    Rows(std::int64_t set, std::string path, std::size_t cols) : set_(set), path_(std::move(path)), cols_(cols) {}
    std::int64_t set_ = -1;  ///< hid_t of the dataset
    std::string path_;
    std::size_t cols_ = 0;
  };
  Rows create_rows(const std::string& path, std::size_t rows, std::size_t cols);

  /// Attributes on an existing group or dataset ("/" is the file).
  void set_attribute(const std::string& object, const std::string& name, const std::string& value);
  void set_attribute(const std::string& object, const std::string& name, double value);
  void set_attribute(const std::string& object, const std::string& name, std::uint64_t value);

  [[nodiscard]] bool exists(const std::string& path) const;
  [[nodiscard]] std::vector<double> read_doubles(const std::string& path) const;
  [[nodiscard]] std::vector<std::uint64_t> read_uint64(const std::string& path) const;
  [[nodiscard]] std::vector<std::string> read_strings(const std::string& path) const;
  [[nodiscard]] std::string read_string_attribute(const std::string& object, const std::string& name) const;
  [[nodiscard]] double read_double_attribute(const std::string& object, const std::string& name) const;
  [[nodiscard]] bool has_attribute(const std::string& object, const std::string& name) const;
  /// Names of the members of a group.
  [[nodiscard]] std::vector<std::string> list(const std::string& group) const;

 private:
  std::int64_t id_ = -1;  ///< hid_t of the open file
  std::string path_;
};

}  // namespace rdea::uq
