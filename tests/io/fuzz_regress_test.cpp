// tests/io/fuzz_regress_test.cpp — replays the fuzzers' findings.
//
// Every file under fuzz/regressions/<target>/ (a minimised input that once
// crashed, hung or tripped a sanitizer; docs/FUZZING.md says what each was),
// every seed under fuzz/corpus/<target>/ and the bad photometric files of
// tests/io/badinput/corpus/ (ies_*, ldt_*) go through exactly what the
// libFuzzer target does with it (fuzz/harness.h): the reader must either
// succeed or throw InputError, which the harness catches. Another exception
// fails the test; a crash kills it; BEAMRAD_SANITIZE=ON makes memory errors
// and undefined behaviour fail too. Each file must also finish well within
// the fuzzers' -timeout of 10 s.
#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "fuzz/harness.h"

namespace {

namespace fs = std::filesystem;

struct Input {
  std::string target;
  fs::path file;
};

void PrintTo(const Input& in, std::ostream* os) {
  *os << in.target << ": " << in.file.string();
}

std::vector<Input> Inputs() {
  std::vector<Input> inputs;
  for (const char* target : {"obj", "mtl", "ply", "off", "mgf", "sensors", "ies", "ldt"})
    for (const char* kind : {"regressions", "corpus"}) {
      const fs::path dir = fs::path(BEAMRAD_SOURCE_DIR) / "fuzz" / kind / target;
      std::error_code ec;
      std::vector<fs::path> files;
      for (const auto& e : fs::directory_iterator(dir, ec))
        if (e.is_regular_file()) files.push_back(e.path());
      std::sort(files.begin(), files.end());
      for (const fs::path& f : files) inputs.push_back({target, f});
    }
  // The bad photometric files of the command-line contract (tests/io/badinput/corpus/ies_*,
  // ldt_*) are fuzz seeds too (scripts/fuzz.sh copies that folder): each goes through the
  // harness as well and must end in InputError, not a crash.
  std::vector<fs::path> bad;
  std::error_code ec;
  const fs::path corpus = fs::path(BEAMRAD_SOURCE_DIR) / "tests" / "io" / "badinput" / "corpus";
  for (const auto& e : fs::directory_iterator(corpus, ec))
    if (e.is_regular_file()) bad.push_back(e.path());
  std::sort(bad.begin(), bad.end());
  for (const fs::path& f : bad) {
    const std::string name = f.filename().string();
    if (name.rfind("ies_", 0) == 0) inputs.push_back({"ies", f});
    if (name.rfind("ldt_", 0) == 0) inputs.push_back({"ldt", f});
  }
  return inputs;
}

void Replay(const std::string& target, const std::string& bytes) {
  const auto* data = reinterpret_cast<const uint8_t*>(bytes.data());
  namespace bf = beamrad::fuzz;
  if (target == "obj")
    bf::FuzzObj(data, bytes.size());
  else if (target == "mtl")
    bf::FuzzMtl(data, bytes.size());
  else if (target == "ply")
    bf::FuzzPly(data, bytes.size());
  else if (target == "off")
    bf::FuzzOff(data, bytes.size());
  else if (target == "mgf")
    bf::FuzzMgf(data, bytes.size());
  else if (target == "sensors")
    bf::FuzzSensors(data, bytes.size());
  else if (target == "ies")
    bf::FuzzIes(data, bytes.size());
  else if (target == "ldt")
    bf::FuzzLdt(data, bytes.size());
  else
    FAIL() << "unknown target " << target;
}

class FuzzRegression : public testing::TestWithParam<Input> {};

TEST_P(FuzzRegression, SucceedsOrThrowsInputError) {
  const Input& in = GetParam();
  std::ifstream f(in.file, std::ios::binary);
  ASSERT_TRUE(f) << in.file;
  const std::string bytes((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  const auto start = std::chrono::steady_clock::now();
  EXPECT_NO_THROW(Replay(in.target, bytes)) << in.file;
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  EXPECT_LT(seconds, 10.0) << in.file << " took " << seconds << " s";
}

std::string Name(const testing::TestParamInfo<Input>& info) {
  std::string name = info.param.target + "_" +
                     info.param.file.parent_path().parent_path().filename().string() + "_" +
                     info.param.file.filename().string();
  for (char& c : name)
    if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
  return name;
}

INSTANTIATE_TEST_SUITE_P(Files, FuzzRegression, testing::ValuesIn(Inputs()), Name);

}  // namespace
