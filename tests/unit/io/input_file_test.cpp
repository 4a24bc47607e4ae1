#include "io/atomic_output.hpp"

#include <sys/stat.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include <gtest/gtest.h>

#include "core/error.hpp"
#include "support/test_support.hpp"

namespace sublens::io {
namespace {

std::string read_all(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

TEST(InputFile, RegularFileIsUsedInPlace) {
  testing::ScratchDir dir;
  std::ofstream(dir.file("a.json")) << "{\"x\": 1}";
  InputFile input(dir.file("a.json"));
  EXPECT_EQ(input.local_path(), dir.file("a.json"));
  EXPECT_EQ(input.sha256(), sha256_of_bytes("{\"x\": 1}"));
}

// bash's <(...) hands a tool /dev/fd/N, a pipe that can be read once; the tools read an input
// more than once (format sniff, parse, sha256), so it must be spooled to a regular file.
TEST(InputFile, PipeGivenByNameIsSpooledAndReadableTwice) {
  testing::ScratchDir dir;
  const std::string fifo = dir.file("pipe");
  ASSERT_EQ(mkfifo(fifo.c_str(), 0600), 0);
  const std::string content = "SIMPLE  = not really FITS, but a pipe's bytes\n";
  std::thread writer([&] { std::ofstream(fifo, std::ios::binary) << content; });
  std::string local;
  {
    InputFile input(fifo);
    local = input.local_path();
    if (local == fifo) {
      read_all(fifo);  // an InputFile that never opened the pipe leaves the writer blocked: drain it
      writer.join();
      FAIL() << "the pipe was used in place, not spooled";
    }
    writer.join();
    EXPECT_TRUE(std::filesystem::is_regular_file(local));
    EXPECT_EQ(read_all(local), content);
    EXPECT_EQ(read_all(local), content);
    EXPECT_EQ(input.sha256(), sha256_of_bytes(content));
    EXPECT_EQ(input.given(), fifo);
  }
  EXPECT_FALSE(std::filesystem::exists(local)) << "the spooled copy outlived its InputFile";
}

TEST(InputFile, MissingFileNamesIt) {
  testing::ScratchDir dir;
  try {
    InputFile input(dir.file("absent.json"));
    FAIL() << "accepted a missing file";
  } catch (const core::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("absent.json"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace sublens::io
