// Outputs that never exist half-written: write to a temporary file in the target's folder,
// rename on success, remove on failure. "-" streams the finished file to stdout.
#pragma once

#include <string>

namespace sublens::io {

class AtomicOutput {
 public:
  explicit AtomicOutput(std::string target);
  AtomicOutput(const AtomicOutput&) = delete;
  AtomicOutput& operator=(const AtomicOutput&) = delete;
  ~AtomicOutput();  // removes the temporary file unless commit() ran

  // Where the writer should put the bytes (a fresh path that does not exist yet).
  const std::string& temp_path() const { return temp_path_; }
  const std::string& target() const { return target_; }
  // Renames the temporary file over the target (or copies it to stdout for "-").
  void commit();

 private:
  std::string target_;
  std::string temp_path_;
  bool committed_ = false;
};

void write_text_atomic(const std::string& path, const std::string& content);

// A readable local path for an input: "-" (stdin), or a pipe given by name (bash's <(...)), is
// spooled to a temporary file that lives as long as this object. Also gives the sha256 of the
// bytes for provenance.
class InputFile {
 public:
  explicit InputFile(std::string path);
  InputFile(const InputFile&) = delete;
  InputFile& operator=(const InputFile&) = delete;
  ~InputFile();
  const std::string& given() const { return given_; }
  const std::string& local_path() const { return local_; }
  std::string sha256() const;

 private:
  std::string given_;
  std::string local_;
  bool spooled_ = false;
};

// Hex sha256 of a file's bytes (InputError naming the file when unreadable).
std::string sha256_of_file(const std::string& path);
std::string sha256_of_bytes(const std::string& bytes);

}  // namespace sublens::io
