// Shared helpers for the GoogleTest suite: a scratch folder per test and a relative
// closeness check with an absolute floor that names what failed.
#pragma once

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <string>

#include <gtest/gtest.h>

namespace sublens::testing {

// A fresh folder under TMPDIR, removed when the object goes.
class ScratchDir {
 public:
  ScratchDir() {
    const auto base = std::filesystem::temp_directory_path();
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    std::string name = "sublens-test-";
    if (info) name += std::string(info->test_suite_name()) + "-" + info->name();
    path_ = base / (name + "-" + std::to_string(::getpid()));
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~ScratchDir() {
    std::error_code ignored;
    std::filesystem::remove_all(path_, ignored);
  }
  std::string file(const std::string& name) const { return (path_ / name).string(); }
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

// |a - b| <= max(rtol * |b|, atol)
inline ::testing::AssertionResult IsClose(double a, double b, double rtol, double atol = 0.0) {
  const double tolerance = std::max(rtol * std::abs(b), atol);
  if (std::abs(a - b) <= tolerance && std::isfinite(a)) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << a << " vs " << b << ": difference " << std::abs(a - b)
                                       << " > tolerance " << tolerance << " (rtol " << rtol
                                       << ", atol " << atol << ")";
}

// The worse of a running worst error and a new one, NaN once either is NaN (std::max(worst,
// NaN) would keep worst, so errors that are NaN everywhere would pass a bound).
inline double worst_of(double worst, double error) {
  if (std::isnan(worst) || std::isnan(error)) return std::nan("");
  return std::max(worst, error);
}

// Path to a file in ../shared/reference (SUBLENS_SHARED overrides the shared folder).
inline std::string shared_reference(const std::string& name) {
  const char* shared = std::getenv("SUBLENS_SHARED");
  std::filesystem::path root = shared ? std::filesystem::path(shared) : std::filesystem::path();
  if (root.empty()) {
    for (auto dir = std::filesystem::current_path(); !dir.empty(); dir = dir.parent_path()) {
      if (std::filesystem::exists(dir / ".." / "shared" / "reference")) {
        root = dir / ".." / "shared";
        break;
      }
      if (dir == dir.parent_path()) break;
    }
  }
  return (root / "reference" / name).string();
}

}  // namespace sublens::testing
