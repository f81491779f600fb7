#pragma once
// OpenFOAM dictionary files: the one writer every generated dictionary goes through
// (FoamFile header, entries, sub-dictionaries, lists, nonuniform fields), and the one
// reader for what mpapic takes back (volVectorField / volScalarField values).
// Format: OpenFOAM user guide, "Input/output file format".

#include <array>
#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <vector>

namespace mpapic {

class FoamDictionary;

// One value of an entry: a token run ("Gauss linear", "1e-06", "(0 0 1)"), a list of
// values, a dictionary, or a named dictionary as a list item ("name { ... }").
struct FoamValue {
  enum class Kind { tokens, list, dictionary };
  Kind kind = Kind::tokens;
  std::string text;                // tokens; for a list, what precedes "(" (e.g. "nonuniform List<vector> 12")
  std::vector<FoamValue> items;    // list items
  std::shared_ptr<FoamDictionary> dict;
  bool one_per_line = false;       // list layout

  FoamValue() = default;
  FoamValue(const char* t) : text(t) {}                  // NOLINT: entries read as OpenFOAM's
  FoamValue(std::string t) : text(std::move(t)) {}       // NOLINT
  FoamValue(double x);                                   // NOLINT: full precision
  FoamValue(int x) : text(std::to_string(x)) {}          // NOLINT
  FoamValue(long x) : text(std::to_string(x)) {}         // NOLINT
};

namespace foam {
// "(x y z)"
FoamValue vector(const std::array<double, 3>& v);
// "(a b c)" inline, or one item per line for long lists.
FoamValue list(std::vector<FoamValue> items, bool one_per_line = false);
// "name { ... }" inside a list (blockMesh boundary, topoSet actions).
FoamValue named(const std::string& name, const FoamDictionary& d);
// "uniform (x y z)" / "uniform s"
FoamValue uniform(const FoamValue& v);
// "nonuniform List<vector> N ( (..) ... )": per-cell or per-face values.
FoamValue vector_field(const std::vector<std::array<double, 3>>& values);
FoamValue scalar_field(const std::vector<double>& values);
// "[0 2 -1 0 0 0 0]": dimensions (kg m s K mol A cd).
FoamValue dimensions(const std::array<int, 7>& dims);
// "[0 2 -1 0 0 0 0]" followed by a value: a dimensioned entry.
FoamValue dimensioned(const std::array<int, 7>& dims, double value);
// "$name": refers to another entry
FoamValue ref(const std::string& name);
// Token runs built from values: join({"hex", list(ids), list(n), "simpleGrading", list(g)}).
FoamValue join(const std::vector<FoamValue>& parts);
}  // namespace foam

class FoamDictionary {
 public:
  // Appends (or replaces, keeping the position) an entry "key value;".
  FoamDictionary& set(const std::string& key, FoamValue value);
  // Sub-dictionary "key { ... }", created on first use.
  FoamDictionary& sub(const std::string& key);
  // A bare directive such as "#includeEtc \"caseDicts/...\"" (written without ';').
  FoamDictionary& directive(const std::string& line);

  bool contains(const std::string& key) const;
  const FoamValue& at(const std::string& key) const;
  const std::vector<std::pair<std::string, FoamValue>>& entries() const { return entries_; }

  // The dictionary body, indented by `indent` levels.
  std::string body(int indent = 0) const;

 private:
  std::vector<std::pair<std::string, FoamValue>> entries_;  // key "" marks a directive
};

// Writes a complete file: banner, FoamFile { version format class location object }, body.
void write_foam_file(const std::filesystem::path& file, const std::string& foam_class,
                     const std::string& object, const FoamDictionary& dict,
                     const std::string& location = "");
std::string foam_file_text(const std::string& foam_class, const std::string& object,
                           const FoamDictionary& dict, const std::string& location = "");

// A geometric field read back from an OpenFOAM field file (ascii): the internal values
// and each patch's "value" list (when present). Uniform entries are expanded to `cells`
// values only for the internal field when its size is known from a nonuniform patch list;
// otherwise a uniform field keeps one value and `uniform` is true.
struct FoamFieldValues {
  bool uniform = false;
  std::vector<std::array<double, 3>> internal;  // scalars in component 0
  std::map<std::string, std::vector<std::array<double, 3>>> patches;
};
// Throws std::runtime_error naming the file on anything it cannot parse.
FoamFieldValues read_foam_field(const std::filesystem::path& file);

}  // namespace mpapic
