#include "cli/tool.hpp"

#include <filesystem>
#include <iostream>

#include "core/error.hpp"
#include "core/version.hpp"
#include "io/atomic_output.hpp"

namespace sublens::cli {

Tool::Tool(std::string name, std::string description, int argc, char** argv, Output output_mode)
    : name_(std::move(name)), app_(std::move(description), name_), argc_(argc), argv_(argv) {
  provenance_ = io::Provenance::for_tool(name_, argc, argv);
  app_.set_version_flag("--version", name_ + " (sublens) " + core::version() + " [" +
                                         core::git_commit() + "]");
  if (output_mode != Output::kNone) {
    auto* option = app_.add_option("-o,--output", common_.output,
                                   output_mode == Output::kFolder ? "output folder (made when missing)"
                                                                  : "output file ('-' for stdout where supported)");
    if (output_mode != Output::kOptional) option->required();
  }
  app_.add_option("--seed", common_.seed, "random seed (same inputs and seed give the same outputs)")
      ->check(non_negative_integer())
      ->capture_default_str();
  app_.add_option("--threads", common_.threads, "worker threads")
      ->check(CLI::Range(1, 1024))
      ->capture_default_str();
  app_.add_flag("-q,--quiet", common_.quiet, "no progress messages on stderr");
}

void Tool::record_input(const std::string& given_path, const std::string& local_path) {
  provenance_.add_input(given_path, io::sha256_of_file(local_path));
}

std::string Tool::make_output_folder() const {
  const std::string& folder = common_.output;
  if (folder == "-") {
    throw core::InputError(core::Location{"", "-o"}, "this tool writes a folder of files, not a stream", "\"-\"",
                           "a folder name");
  }
  if (std::filesystem::exists(folder) && !std::filesystem::is_directory(folder)) {
    throw core::InputError(core::Location{folder, ""}, "exists and is not a folder", {}, "a folder for -o (or a new name)");
  }
  std::filesystem::create_directories(folder);
  return folder;
}

void Tool::progress(const std::string& line) const {
  if (!common_.quiet) std::cerr << name_ << ": " << line << std::endl;
}

int Tool::run(const std::function<void()>& body) {
  try {
    app_.parse(argc_, argv_);
  } catch (const CLI::CallForHelp& e) {
    return app_.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app_.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app_.exit(e);
  } catch (const CLI::ParseError& e) {
    std::cerr << name_ << ": " << e.what() << " (see " << name_ << " --help)" << std::endl;
    return static_cast<int>(core::ExitCode::kUsage);
  }
  provenance_.seed = common_.seed;
  provenance_.threads = common_.threads;
  try {
    body();
    return 0;
  } catch (const core::Error& e) {
    std::cerr << name_ << ": " << e.what() << std::endl;
    return static_cast<int>(e.exit_code());
  } catch (const std::bad_alloc&) {
    std::cerr << name_ << ": out of memory" << std::endl;
    return static_cast<int>(core::ExitCode::kNumerical);
  } catch (const std::exception& e) {
    std::cerr << name_ << ": internal error: " << e.what()
              << " (this is a bug in sublens; please report it with the command line)" << std::endl;
    return static_cast<int>(core::ExitCode::kInternal);
  }
}

}  // namespace sublens::cli
