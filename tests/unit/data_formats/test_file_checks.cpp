// Writers that used to leave truncated files and exit 0 on a full disk, and readers that
// crashed, leaked or accepted wrong files. Each test names what went wrong before.
#include <gtest/gtest.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <csignal>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "data_formats/file_write.hpp"
#include "data_formats/grid_frame.hpp"
#include "data_formats/reference.hpp"
#include "tests/support/error_message.hpp"

namespace mpapic {
namespace {

namespace fs = std::filesystem;

fs::path fresh_dir(const std::string& name) {
  const fs::path d = fs::path(MPAPIC_BINARY_DIR) / "test_output" / "file_checks" / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

std::string slurp(const fs::path& f) {
  std::ifstream in(f, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

void spit(const fs::path& f, const std::string& text) { std::ofstream(f, std::ios::binary) << text; }

using mpapic::testing::message_of;

// Runs `body` in a child process whose files may not grow past `limit` bytes (a full
// disk, as far as write(2) can tell: EFBIG). Returns the child's exit code.
template <class F>
int with_file_size_limit(rlim_t limit, F&& body) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    std::signal(SIGXFSZ, SIG_IGN);
    rlimit r{limit, limit};
    ::setrlimit(RLIMIT_FSIZE, &r);
    ::_exit(body());
  }
  int status = 0;
  ::waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

GridFrame small_frame(int n) {
  GridFrame f;
  f.cells = {n, n, 1};
  auto& v = f.add("velocity", 3);
  for (std::size_t i = 0; i < v.values.size(); ++i) v.values[i] = std::sin(double(i));  // incompressible noise
  return f;
}

// On a full disk the writers left a truncated file (run.json of 0 bytes, fields.pvd cut at
// 4096 bytes) and nobody noticed. Now: WriteError naming the file, the old content intact,
// no temporary left behind.
TEST(FileWrite, AFailedWriteThrowsNamingTheFileAndKeepsTheOldOne) {
  const fs::path d = fresh_dir("full");
  const fs::path json = d / "run.json", vti = d / "fields_00001.vti", pvd = d / "fields.pvd";
  write_text_file(json, "{\"status\": \"old\"}\n");
  write_vti(small_frame(4), vti);
  write_pvd({{0.0, "fields_00001.vti"}}, pvd);
  const std::string old_json = slurp(json), old_vti = slurp(vti), old_pvd = slurp(pvd);
  const std::string big(100000, 'x');
  EXPECT_EQ(with_file_size_limit(4096, [&] {
              const std::string m = message_of([&] { write_text_file(json, big); });
              return m.find(json.string() + ": write failed") == 0 ? 0 : 1;
            }),
            0);
  EXPECT_EQ(with_file_size_limit(2048, [&] {
              const std::string m = message_of([&] { write_vti(small_frame(64), vti); });
              return m.find(vti.string()) == 0 ? 0 : 1;
            }),
            0);
  std::vector<PvdEntry> many;
  for (int k = 0; k < 400; ++k) many.push_back({0.1 * k, "fields_00001.vti"});
  EXPECT_EQ(with_file_size_limit(4096, [&] {
              const std::string m = message_of([&] { write_pvd(many, pvd); });
              return m.find(pvd.string()) == 0 ? 0 : 1;
            }),
            0);
  EXPECT_EQ(slurp(json), old_json);
  EXPECT_EQ(slurp(vti), old_vti);
  EXPECT_EQ(slurp(pvd), old_pvd);
  for (const auto& e : fs::directory_iterator(d)) EXPECT_FALSE(e.path().string().ends_with(".tmp")) << e.path();
  // check --update wrote through a stream whose errors showed only at close: a 0-byte file.
  ReferenceMetrics ref;
  ref.metrics["a"] = ReferenceEntry{1.0, Tolerance{}, ""};
  const fs::path rf = d / "ref.json";
  write_reference(rf, ref);
  const std::string old_ref = slurp(rf);
  ref.metrics["a"].note = std::string(50000, 'n');
  EXPECT_EQ(with_file_size_limit(1024, [&] {
              try {
                write_reference(rf, ref);
              } catch (const WriteError& e) {
                return std::string(e.what()).find(rf.string()) == 0 ? 0 : 1;
              }
              return 2;
            }),
            0);
  EXPECT_EQ(slurp(rf), old_ref);
}

TEST(FileWrite, OutputDirectoryProblemsAreBadInput) {
  const fs::path d = fresh_dir("dirs");
  spit(d / "a_file", "x");
  EXPECT_THROW(require_writable_directory(d / "a_file", "output directory"), PathError);
  EXPECT_THROW(require_writable_directory(d / "a_file" / "sub", "output directory"), PathError);
  EXPECT_NO_THROW(require_writable_directory(d / "new" / "deeper", "output directory"));
  EXPECT_TRUE(fs::is_directory(d / "new" / "deeper"));
}

// A .pvd of 200,000 nested elements overflowed the stack in VTK's recursive destructor.
TEST(VtkReaders, DeeplyNestedXmlIsRefusedBeforeVtkParsesIt) {
  const fs::path d = fresh_dir("deep");
  std::string deep = "<?xml version=\"1.0\"?>\n";
  for (int k = 0; k < 200000; ++k) deep += "<a>";
  for (int k = 0; k < 200000; ++k) deep += "</a>";
  spit(d / "deep.pvd", deep);
  spit(d / "deep.vti", deep);
  EXPECT_NE(message_of([&] { read_pvd(d / "deep.pvd"); }).find("deep.pvd: XML nested more than 32"), std::string::npos);
  EXPECT_NE(message_of([&] { read_vti(d / "deep.vti"); }).find("deep.vti: XML nested more than 32"), std::string::npos);
  // What the solver writes is shallow and reads back.
  write_vti(small_frame(4), d / "ok.vti");
  EXPECT_EQ(read_vti(d / "ok.vti").find("velocity")->values.size(), 48u);
}

// timestep="inf" entries were dropped without a word; "abc" threw from std::stod (and
// leaked the element tree: LeakSanitizer).
TEST(VtkReaders, PvdTimesMustBeFiniteNumbers) {
  const fs::path d = fresh_dir("pvd");
  for (const char* t : {"inf", "nan", "abc", "", "1e400"}) {
    spit(d / "f.pvd", std::string("<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\"><Collection>\n") +
                          "<DataSet timestep=\"0\" file=\"a.vti\"/>\n<DataSet timestep=\"" + t +
                          "\" file=\"b.vti\"/>\n</Collection></VTKFile>\n");
    const std::string m = message_of([&] { read_pvd(d / "f.pvd"); });
    EXPECT_NE(m.find("f.pvd: DataSet 1: timestep: expected a finite number"), std::string::npos) << t << ": " << m;
  }
  EXPECT_NE(message_of([&] { read_pvd(d); }).find("no such file"), std::string::npos);  // a directory
}

// A .vti whose arrays hold 4x the grid's data was accepted (and indexed past the grid).
TEST(VtkReaders, ArraysMustHoldOneValuePerPoint) {
  const fs::path d = fresh_dir("vti");
  write_vti(small_frame(8), d / "big.vti");  // 8 x 8 data ...
  std::string text = slurp(d / "big.vti");
  const std::string extent = "WholeExtent=\"0 7 0 7 0 0\"";
  ASSERT_NE(text.find(extent), std::string::npos);
  // ... declared as a 4 x 4 grid (the piece extent too): 4x the data of the grid.
  for (std::size_t at; (at = text.find("0 7 0 7 0 0")) != std::string::npos;) text.replace(at, 11, "0 3 0 3 0 0");
  spit(d / "big.vti", text);
  const std::string m = message_of([&] { read_vti(d / "big.vti"); });
  EXPECT_NE(m.find("big.vti"), std::string::npos) << m;
}

// Found by fuzzing: a corrupted count of compressed blocks had VTK allocate and scan for
// over 10 s (ASan); the block headers are checked against the extent before VTK reads.
TEST(VtkReaders, CorruptBlockHeadersAreRefusedBeforeVtkReads) {
  const fs::path d = fresh_dir("blocks");
  write_vti(small_frame(4), d / "f.vti");
  std::string text = slurp(d / "f.vti");
  const auto data = text.find('_', text.find("<AppendedData")) + 1;  // velocity's block header
  ASSERT_EQ(text.substr(data, 4), std::string("\x01\0\0\0", 4));  // one block (UInt32 header)
  text.replace(data, 4, std::string("\xff\xff\xff\x7f", 4));
  spit(d / "f.vti", text);
  const std::string m = message_of([&] { read_vti(d / "f.vti"); });
  EXPECT_NE(m.find("f.vti: array \"velocity\": its data block header is corrupt"), std::string::npos) << m;
}

// The file as ParaView's other data modes write it (inline base64 "binary", base64-encoded
// appended data, uncompressed), and the same corrupted block count in each: the check
// must read the headers as VTK does, or it refuses good files or lets bad ones through.
TEST(VtkReaders, EveryVtkDataModeReadsAndACorruptBlockCountInEachIsRefused) {
  const fs::path d = fresh_dir("modes");
  const GridFrame frame = small_frame(4);
  for (bool inline_binary : {false, true})
    for (bool base64 : {false, true})
      for (bool zlib : {false, true}) {
        if (inline_binary && !base64) continue;  // inline binary is always base64
        const std::string mode = std::string(inline_binary ? "inline" : "appended") + (base64 ? " base64" : " raw") +
                                 (zlib ? " zlib" : "");
        write_vti(frame, d / "f.vti", VtiLayout{!inline_binary, base64, zlib});
        std::string text = slurp(d / "f.vti");
        const GridFrame back = read_vti(d / "f.vti");
        ASSERT_NE(back.find("velocity"), nullptr) << mode;
        EXPECT_EQ(back.find("velocity")->values, frame.find("velocity")->values) << mode;
        // The first header word is the block count (compressed) or the byte count: make it huge.
        std::size_t data = inline_binary ? text.find_first_not_of(" \n", text.find('>', text.find("Name=\"velocity\"")) + 1)
                                         : text.find('_', text.find("<AppendedData")) + 1;
        text.replace(data, base64 ? 4 : 3, base64 ? "////" : "\xff\xff\xff");
        spit(d / "f.vti", text);
        const std::string m = message_of([&] { read_vti(d / "f.vti"); });
        EXPECT_NE(m.find("f.vti: array \"velocity\": its data block"), std::string::npos) << mode << ": " << m;
      }
}

// Found by fuzzing (each made VTK allocate gigabytes or leak): a control character where
// the newline before the appended data's '_' was (VTK then reads the data 4 bytes early),
// an array tag whose format attribute was lost, and a Piece other than the WholeExtent.
TEST(VtkReaders, FuzzedTagsAreRefusedBeforeVtkReads) {
  const fs::path d = fresh_dir("tags");
  write_vti(small_frame(4), d / "good.vti");
  const std::string good = slurp(d / "good.vti");
  auto refused = [&](std::string text, const std::string& expect) {
    spit(d / "f.vti", text);
    const std::string m = message_of([&] { read_vti(d / "f.vti"); });
    EXPECT_NE(m.find(expect), std::string::npos) << m;
  };
  std::string t = good;
  t[t.find('_', t.find("<AppendedData")) - 4] = '\x0e';
  refused(t, "f.vti: AppendedData: expected '_' before the data");
  t = good;
  t.replace(t.find("format=\"appended\""), 17, "fxrmat=\"appended\"");
  refused(t, "f.vti: array \"velocity\": format: expected ascii, binary or appended");
  t = good;
  t.replace(t.find("<Piece Extent=\"0 3 0 3 0 0\""), 28, "<Piece Extent=\"0 6 0 3 0 0\"");
  refused(t, "f.vti: Piece Extent: expected equal to the WholeExtent (0 3 0 3 0 0), got 0 6 0 3 0 0");
  // A piece short of the WholeExtent: VTK would read the missing row as zeros (and leak when
  // the piece's data then fail to decode; found by the CI fuzz pass on 2026-12-22).
  t = good;
  t.replace(t.find("WholeExtent=\"0 3 0 3 0 0\""), 25, "WholeExtent=\"0 3 0 4 0 0\"");
  refused(t, "f.vti: Piece Extent: expected equal to the WholeExtent (0 3 0 4 0 0), got 0 3 0 3 0 0");
  t = good;
  const std::size_t piece = t.find("    <Piece"), end = t.find("</Piece>") + 9;
  t.insert(end, t.substr(piece, end - piece));
  refused(t, "f.vti: ImageData: expected one Piece, found 2");
}

// check's reference reader: 1e400 (json out_of_range) and a directory aborted (exit 134);
// --default-tolerance relative:inf wrote "amount": null.
TEST(ReferenceReader, OverflowDirectoriesAndInfiniteTolerancesAreReferenceErrors) {
  const fs::path d = fresh_dir("reference");
  spit(d / "big.json", R"({"metrics": {"a": {"value": 1e400, "tolerance": "relative", "amount": 0.1}}})");
  EXPECT_NE(message_of([&] { read_reference(d / "big.json"); }).find("big.json: not valid JSON"), std::string::npos);
  EXPECT_THROW(read_reference(d / "big.json"), ReferenceError);
  EXPECT_THROW(read_reference(d), ReferenceError);
  EXPECT_NE(message_of([&] { read_reference(d); }).find("is a directory"), std::string::npos);
  for (const char* t : {"relative:inf", "absolute:nan", "interval:-inf:1", "relative:1e400"})
    EXPECT_THROW(parse_tolerance(t), ReferenceError) << t;
  spit(d / "types.json", R"({"metrics": {"a": {"value": 1.0, "tolerance": "relative", "amount": 0.1, "note": 5}}})");
  EXPECT_NO_THROW(read_reference(d / "types.json"));
}

}  // namespace
}  // namespace mpapic
