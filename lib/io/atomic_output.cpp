#include "io/atomic_output.hpp"

#include <unistd.h>

#include <atomic>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <vector>

#include <openssl/evp.h>

#include "core/error.hpp"

namespace sublens::io {

namespace fs = std::filesystem;
using core::InputError;
using core::Location;

namespace {

std::atomic<int> temp_counter{0};

std::string temp_name_beside(const std::string& target) {
  const fs::path path(target);
  const fs::path folder = path.has_parent_path() ? path.parent_path() : fs::path(".");
  const std::string name = "." + path.filename().string() + ".tmp." + std::to_string(getpid()) +
                           "." + std::to_string(temp_counter++);
  return (folder / name).string();
}

std::string temp_name_in_tmpdir(const std::string& stem) {
  const char* tmpdir = std::getenv("TMPDIR");
  const fs::path folder = tmpdir && *tmpdir ? fs::path(tmpdir) : fs::temp_directory_path();
  return (folder / ("sublens-" + stem + "." + std::to_string(getpid()) + "." +
                    std::to_string(temp_counter++)))
      .string();
}

}  // namespace

AtomicOutput::AtomicOutput(std::string target) : target_(std::move(target)) {
  if (target_.empty()) throw InputError(Location{"", "--output"}, "empty output path");
  if (target_ == "-") {
    temp_path_ = temp_name_in_tmpdir("stdout");
    return;
  }
  const fs::path path(target_);
  if (path.has_parent_path() && !fs::is_directory(path.parent_path())) {
    throw InputError(Location{target_, {}}, "the output's folder does not exist",
                     path.parent_path().string());
  }
  if (fs::is_directory(path)) {
    throw InputError(Location{target_, {}}, "the output path is a folder", {}, "a file path");
  }
  temp_path_ = temp_name_beside(target_);
}

AtomicOutput::~AtomicOutput() {
  if (!committed_) {
    std::error_code ignored;
    fs::remove(temp_path_, ignored);
  }
}

void AtomicOutput::commit() {
  if (committed_) return;
  if (!fs::exists(temp_path_)) {
    throw core::InternalError("AtomicOutput::commit: nothing was written to " + temp_path_);
  }
  if (target_ == "-") {
    std::ifstream in(temp_path_, std::ios::binary);
    std::cout << in.rdbuf();
    std::cout.flush();
    std::error_code ignored;
    fs::remove(temp_path_, ignored);
  } else {
    std::error_code error;
    fs::rename(temp_path_, target_, error);
    if (error) {
      throw InputError(Location{target_, {}}, "cannot move the finished output into place",
                       error.message());
    }
  }
  committed_ = true;
}

void write_text_atomic(const std::string& path, const std::string& content) {
  AtomicOutput output(path);
  {
    std::ofstream out(output.temp_path(), std::ios::binary);
    if (!out) throw InputError(Location{path, {}}, "cannot open the output for writing");
    out << content;
    out.close();
    if (!out) throw InputError(Location{path, {}}, "writing the output failed");
  }
  output.commit();
}

InputFile::InputFile(std::string path) : given_(std::move(path)) {
  std::ifstream stream;
  if (given_ != "-") {
    std::error_code error;
    const auto status = fs::status(given_, error);
    if (error || !fs::exists(status)) throw InputError(Location{given_, {}}, "no such file");
    // A pipe or terminal (bash's <(...) is /dev/fd/N) can be read only once, and the tools read
    // an input more than once (a format sniff, the parse, its sha256): spool it like stdin.
    if (!fs::is_fifo(status) && !fs::is_character_file(status) && !fs::is_socket(status)) {
      local_ = given_;
      return;
    }
    stream.open(given_, std::ios::binary);
    if (!stream) throw InputError(Location{given_, {}}, "cannot be read", "a readable pipe");
  }
  local_ = temp_name_in_tmpdir("stdin");
  std::ofstream out(local_, std::ios::binary);
  out << (given_ == "-" ? std::cin.rdbuf() : stream.rdbuf());
  spooled_ = true;
}

InputFile::~InputFile() {
  if (spooled_) {
    std::error_code ignored;
    fs::remove(local_, ignored);
  }
}

std::string InputFile::sha256() const { return sha256_of_file(local_); }

namespace {
std::string hex(const unsigned char* digest, unsigned length) {
  static const char* digits = "0123456789abcdef";
  std::string out;
  for (unsigned i = 0; i < length; ++i) {
    out += digits[digest[i] >> 4];
    out += digits[digest[i] & 15];
  }
  return out;
}
}  // namespace

std::string sha256_of_bytes(const std::string& bytes) {
  unsigned char digest[EVP_MAX_MD_SIZE];
  unsigned length = 0;
  EVP_Digest(bytes.data(), bytes.size(), digest, &length, EVP_sha256(), nullptr);
  return hex(digest, length);
}

std::string sha256_of_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(Location{path, {}}, "cannot open the file for reading");
  EVP_MD_CTX* context = EVP_MD_CTX_new();
  EVP_DigestInit_ex(context, EVP_sha256(), nullptr);
  std::vector<char> buffer(1 << 16);
  while (in) {
    in.read(buffer.data(), static_cast<std::streamsize>(buffer.size()));
    EVP_DigestUpdate(context, buffer.data(), static_cast<std::size_t>(in.gcount()));
  }
  unsigned char digest[EVP_MAX_MD_SIZE];
  unsigned length = 0;
  EVP_DigestFinal_ex(context, digest, &length);
  EVP_MD_CTX_free(context);
  return hex(digest, length);
}

}  // namespace sublens::io
