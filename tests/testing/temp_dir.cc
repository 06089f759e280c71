#include "tests/testing/temp_dir.h"

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <sstream>

#include "core/util/subprocess.h"

namespace fs = std::filesystem;

namespace tubescope::testing {

TempDir::TempDir() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  std::string name = info ? std::string(info->test_suite_name()) + "." + info->name() : "test";
  for (char& c : name) {
    if (c == '/') c = '_';
  }
  fs::path base = fs::temp_directory_path() / "tubescope-tests";
  fs::create_directories(base);
  std::string templ = (base / (name + ".XXXXXX")).string();
  if (!mkdtemp(templ.data())) throw std::runtime_error("mkdtemp failed for " + templ);
  path_ = templ;
}

TempDir::~TempDir() {
  std::error_code ec;
  SetTreeWritable(path_, true);
  fs::remove_all(path_, ec);
}

std::map<std::string, std::string> ChecksumTree(const fs::path& root, const std::string& skip) {
  std::map<std::string, std::string> out;
  for (auto it = fs::recursive_directory_iterator(root); it != fs::recursive_directory_iterator();
       ++it) {
    const fs::path rel = fs::relative(it->path(), root);
    if (!skip.empty() && *rel.begin() == skip) {
      if (it->is_directory()) it.disable_recursion_pending();
      continue;
    }
    if (it->is_directory()) {
      out[rel.string() + "/"] = "dir";
      continue;
    }
    std::ifstream in(it->path(), std::ios::binary);
    std::uint64_t h = 1469598103934665603ull;
    std::size_t size = 0;
    char buf[65536];
    while (in.read(buf, sizeof buf) || in.gcount() > 0) {
      for (std::streamsize i = 0; i < in.gcount(); ++i) {
        h = (h ^ static_cast<unsigned char>(buf[i])) * 1099511628211ull;
      }
      size += static_cast<std::size_t>(in.gcount());
    }
    out[rel.string()] = std::to_string(h) + ":" + std::to_string(size);
  }
  return out;
}

void CopyTree(const fs::path& from, const fs::path& to) {
  fs::copy(from, to, fs::copy_options::recursive);
}

void SetTreeWritable(const fs::path& root, bool writable) {
  std::error_code ec;
  if (!fs::exists(root, ec)) return;
  const auto bits = fs::perms::owner_write | fs::perms::group_write | fs::perms::others_write;
  auto apply = [&](const fs::path& p) {
    fs::permissions(p, writable ? fs::perms::owner_write : bits,
                    writable ? fs::perm_options::add : fs::perm_options::remove, ec);
  };
  apply(root);
  for (auto it = fs::recursive_directory_iterator(root, ec);
       it != fs::recursive_directory_iterator(); it.increment(ec)) {
    apply(it->path());
  }
}

void WriteFile(const fs::path& file, const std::string& text) {
  fs::create_directories(file.parent_path());
  std::ofstream out(file, std::ios::binary);
  out << text;
}

std::string ReadFile(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

namespace {
std::string Slurp(const fs::path& p) { return ReadFile(p); }
}  // namespace

CommandResult RunCommand(const std::vector<std::string>& args) {
  TempDir dir;
  const fs::path out = dir / "stdout", err = dir / "stderr";
  CommandResult r;
  try {
    r.exit_code = RunProgram(args, out, err);
  } catch (const std::exception& e) {
    r.err = e.what();
    return r;
  }
  r.out = Slurp(out);
  r.err = Slurp(err);
  return r;
}

CommandResult RunTubescope(const std::vector<std::string>& args) {
  std::vector<std::string> argv{TUBESCOPE_BIN};
  argv.insert(argv.end(), args.begin(), args.end());
  return RunCommand(argv);
}

}  // namespace tubescope::testing
