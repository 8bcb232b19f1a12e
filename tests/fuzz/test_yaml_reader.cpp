// The strict YAML reader refuses what a YAML library accepts silently: a key given twice (the
// library keeps the first value), a list or mapping used as a key (the library's "bad
// conversion" carried no file or key), and text that is not UTF-8 (it would break every JSON
// writer later). Each refusal is an InputError naming the file and the key path; nothing of
// the YAML library escapes.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <string>

#include "auvdx/core/errors.hpp"
#include "auvdx/core/loader.hpp"
#include "auvdx/core/yaml_reader.hpp"

namespace auvdx {
namespace {

std::string read(const std::string& path) {
  std::ifstream in(path);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

std::string data(const std::string& rel) {
  return std::string(AUVDX_DATA_DIR) + "/" + rel;
}

/// Runs `f`, which must throw an InputError (nothing else) naming `file` and `key` and
/// containing every fragment of `contains`, with a message in valid UTF-8.
template <class F>
void expect_refused(F&& f, const std::string& file, const std::string& key,
                    const std::vector<std::string>& contains) {
  try {
    f();
    ADD_FAILURE() << "accepted; expected an error for key '" << key << "'";
  } catch (const InputError& e) {
    const std::string msg = e.what();
    EXPECT_EQ(e.file(), file) << msg;
    EXPECT_EQ(e.key(), key) << msg;
    for (const auto& c : contains) EXPECT_NE(msg.find(c), std::string::npos) << msg;
    EXPECT_TRUE(valid_utf8(msg)) << printable(msg);
  } catch (const std::exception& e) {
    ADD_FAILURE() << "not an InputError: " << e.what();
  }
}

/// Reads every key of the top-level mapping as a string, then finishes.
void read_all(const std::string& text) {
  YamlReader r = YamlReader::from_string(text, "f.yaml");
  for (const std::string& k : r.keys()) r.string(k);
  r.finish();
}

TEST(YamlReaderDuplicateKeys, TopLevelKeyGivenTwiceIsRefused) {
  expect_refused([] { YamlReader::from_string("a: 1\nb: 2\na: 3\n", "f.yaml"); }, "f.yaml", "a",
                 {"given twice"});
}

TEST(YamlReaderDuplicateKeys, NestedKeyGivenTwiceNamesTheKeyPath) {
  YamlReader r = YamlReader::from_string("outer:\n  inner:\n    x: 1\n    x: 2\n", "f.yaml");
  auto outer = r.child("outer");
  ASSERT_TRUE(outer);
  expect_refused([&] { outer->child("inner"); }, "f.yaml", "outer.inner.x", {"given twice"});
}

TEST(YamlReaderDuplicateKeys, KeyGivenTwiceInAListElementNamesTheElement) {
  YamlReader r = YamlReader::from_string("items:\n  - {a: 1}\n  - {b: 1, b: 2}\n", "f.yaml");
  expect_refused([&] { r.children("items"); }, "f.yaml", "items[1].b", {"given twice"});
}

TEST(YamlReaderDuplicateKeys, FlowMappingAndQuotedSpellingsAreTheSameKey) {
  expect_refused([] { YamlReader::from_string("{k: 1, \"k\": 2}", "f.yaml"); }, "f.yaml", "k",
                 {"given twice"});
}

TEST(YamlReaderDuplicateKeys, EveryLoaderRefusesARepeatedValue) {
  // The first value used to win silently: mass_kg 2268 with 1 below it, the second ignored.
  const std::string vehicle = read(data("vehicles/ropos.yaml")) + "mass_kg: 1\n";
  expect_refused([&] { parse_vehicle(vehicle, "v.yaml"); }, "v.yaml", "mass_kg", {"given twice"});
  const std::string gains = read(data("gains/eq28-cl.yaml")) + "k_x_per_s: 0.5\n";
  expect_refused([&] { parse_gains(gains, "g.yaml"); }, "g.yaml", "k_x_per_s", {"given twice"});
  const std::string scenario =
      "duration_s: 10\ntrajectory: {kind: linear, start_m: [0, 0, 0], velocity_m_s: [1, 0, 0],"
      " kind: complex}\n";
  expect_refused([&] { parse_scenario(scenario, "s.yaml", ""); }, "s.yaml", "trajectory.kind",
                 {"given twice"});
}

TEST(YamlReaderComplexKeys, ListOrMappingAsKeyIsRefusedWithItsPath) {
  expect_refused([] { read_all("[a, b]: 1\n"); }, "f.yaml", "[a, b]", {"plain", "a list"});
  expect_refused([] { read_all("{a: 1}: 2\n"); }, "f.yaml", "{a: 1}", {"plain", "a mapping"});
  expect_refused([] { read_all("? [x]\n: 1\n"); }, "f.yaml", "[x]", {"plain"});
  YamlReader r = YamlReader::from_string("outer:\n  [a, b]: 1\n", "f.yaml");
  expect_refused([&] { r.child("outer"); }, "f.yaml", "outer.[a, b]", {"plain"});
}

TEST(YamlReaderComplexKeys, NullKeyIsRefused) {
  expect_refused([] { read_all("~: 1\n"); }, "f.yaml", "null", {"plain", "null"});
  expect_refused([] { read_all("a: 1\nnull: 2\n"); }, "f.yaml", "null", {"plain"});
}

TEST(YamlReaderComplexKeys, LoadersNameTheFileNotTheYamlLibrary) {
  // Used to end in "yaml-cpp: error ... bad conversion" with no file or key.
  const std::string gains = read(data("gains/eq28-cl.yaml")) + "[k_x_per_s, k_y_per_s]: 1\n";
  expect_refused([&] { parse_gains(gains, "g.yaml"); }, "g.yaml", "[k_x_per_s, k_y_per_s]",
                 {"plain"});
}

TEST(YamlReaderComplexKeys, LongOrSelfReferentialKeysAreShortenedInTheMessage) {
  std::string big = "[";
  for (int i = 0; i < 100; ++i) big += "item, ";
  big += "end]: 1\n";
  try {
    read_all(big);
    ADD_FAILURE() << "accepted";
  } catch (const InputError& e) {
    EXPECT_LT(e.key().size(), 60u) << e.key();
    EXPECT_NE(e.key().find("…"), std::string::npos) << e.key();
  }
  // An alias of the key's own anchor makes it cyclic: rendering must still end.
  EXPECT_THROW(read_all("? &k [*k]\n: 1\n"), InputError);
}

TEST(YamlReaderUtf8, Latin1StringIsRefusedNamingFileAndKey) {
  expect_refused(
      [] {
        read_all(
            "name: \"Stra\xdf"
            "e\"\n");
      },
      "f.yaml", "name", {"not valid UTF-8"});
}

TEST(YamlReaderUtf8, Latin1ScenarioNameIsRefusedBeforeAnythingUsesIt) {
  // Finding: a Latin-1 `name:` reached the JSON writer, which threw after partial output.
  std::string s = read(data("scenarios/qv-linear.yaml"));
  s.replace(s.find("name: \"QV"), 9, "name: \"Q\xe9");
  expect_refused([&] { parse_scenario(s, "s.yaml", data("scenarios")); }, "s.yaml", "name",
                 {"not valid UTF-8"});
}

TEST(YamlReaderUtf8, NonUtf8KeyIsRefusedAndShownEscaped) {
  expect_refused([] { read_all("k\xff: 1\n"); }, "f.yaml", "k\\xff", {"not valid UTF-8"});
}

TEST(YamlReaderUtf8, NonUtf8ChoiceIsRefused) {
  YamlReader r = YamlReader::from_string(
      "kind: \"lin\xe9"
      "ar\"\n",
      "f.yaml");
  expect_refused(
      [&] {
        r.choice("kind", {"linear", "complex"});
      },
      "f.yaml", "kind", {"not valid UTF-8"});
}

TEST(YamlReaderUtf8, ValidMultibyteTextIsReturnedUnchanged) {
  const std::string name = "Gr\xc3\xbc\xc3\x9f \xe4\xb8\xad \xf0\x9f\x98\x80";  // Grüß 中 😀
  YamlReader r = YamlReader::from_string("name: \"" + name + "\"\n", "f.yaml");
  EXPECT_EQ(r.string("name"), name);
  r.finish();
}

TEST(YamlReaderUtf8, ValidatorRejectsOverlongSurrogateAndOutOfRangeForms) {
  EXPECT_TRUE(valid_utf8(""));
  EXPECT_TRUE(valid_utf8("ascii"));
  EXPECT_TRUE(valid_utf8("\xc3\xa9"));           // é
  EXPECT_TRUE(valid_utf8("\xf4\x8f\xbf\xbf"));   // U+10FFFF
  EXPECT_FALSE(valid_utf8("\xe9"));              // Latin-1 é
  EXPECT_FALSE(valid_utf8("\xc0\xaf"));          // overlong '/'
  EXPECT_FALSE(valid_utf8("\xe0\x80\xaf"));      // overlong '/'
  EXPECT_FALSE(valid_utf8("\xed\xa0\x80"));      // surrogate U+D800
  EXPECT_FALSE(valid_utf8("\xf4\x90\x80\x80"));  // U+110000
  EXPECT_FALSE(valid_utf8("\xc3"));              // truncated
  EXPECT_FALSE(valid_utf8("\xff"));
  EXPECT_EQ(printable("a\xff"
                      "b\n"),
            "a\\xffb\\x0a");
  EXPECT_EQ(printable("\xc3\xa9t\xc3\xa9"), "\xc3\xa9t\xc3\xa9");
}

TEST(YamlReaderUtf8, SurrogateEscapeInQuotedStringIsRefused) {
  // "\ud800" would decode to a lone surrogate, which no JSON writer accepts.
  expect_refused([] { read_all("name: \"a\\ud800\"\n"); }, "f.yaml", "", {"is not valid YAML"});
}

TEST(YamlReaderUtf8, NonUtf8FileNameIsRefusedShownEscaped) {
  const std::string path = "/nonexistent-dir/bad\xff.yaml";
  try {
    YamlReader::from_file(path);
    ADD_FAILURE() << "accepted";
  } catch (const InputError& e) {
    EXPECT_TRUE(valid_utf8(e.what())) << printable(e.what());
    EXPECT_NE(std::string(e.what()).find("bad\\xff.yaml"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("not valid UTF-8"), std::string::npos) << e.what();
  }
}

TEST(YamlReaderUtf8, ErrorMessagesQuoteBadValuesEscaped) {
  YamlReader r = YamlReader::from_string("x: \"1\xff\"\n", "f.yaml");
  try {
    r.number("x", 0, 10);
    ADD_FAILURE() << "accepted";
  } catch (const InputError& e) {
    EXPECT_TRUE(valid_utf8(e.what())) << printable(e.what());
    EXPECT_NE(std::string(e.what()).find("'1\\xff'"), std::string::npos) << e.what();
  }
}

TEST(YamlReaderExceptions, NothingOfTheYamlLibraryEscapes) {
  // Aliases, cyclic nodes, tags and deep nesting through every accessor: only InputError.
  const std::vector<std::string> texts = {
      "a: &x [*x]\n",
      "a: &x {b: *x}\n",
      "a: !!binary \"not base64 ~~~\"\n",
      "a: !custom {x: 1}\n",
      "a: " + std::string(3000, '[') + std::string(3000, ']') + "\n",
      "a: *undefined\n",
      "a: [1, 2\n",
      "\xef\xbb\xbf"
      "a: 1\n",
      "a: 1\n---\nb: 2\n",
      "[a]: 1\n",
      "a: {[b]: 1}\n",
  };
  for (const std::string& t : texts) {
    try {
      YamlReader r = YamlReader::from_string(t, "f.yaml");
      for (const std::string& k : r.keys()) {
        for (auto&& f : std::vector<std::function<void()>>{
                 [&] { r.number(k, -1e9, 1e9); }, [&] { r.string(k); }, [&] { r.boolean(k); },
                 [&] { r.numbers(k, 0, 10); }, [&] { r.child(k)->child("b"); },
                 [&] { r.children(k); }, [&] { r.choice(k, {"x"}); }}) {
          try {
            f();
          } catch (const InputError&) {
          }
        }
      }
      r.finish();
    } catch (const InputError& e) {
      EXPECT_TRUE(valid_utf8(e.what())) << printable(e.what());
    } catch (const std::exception& e) {
      ADD_FAILURE() << "escaped for input '" << printable(t, 40) << "': " << e.what();
    }
  }
}

TEST(YamlReaderMessages, UnchangedForOrdinaryErrors) {
  YamlReader r = YamlReader::from_string("mass: 1\nother: 2\n", "f.yaml");
  expect_refused([&] { r.number("mass_kg", 0, 10); }, "f.yaml", "mass",
                 {"has no unit; write it with its unit as 'mass_kg'"});
  YamlReader r2 = YamlReader::from_string("a: 1\nzz: 2\n", "f.yaml");
  r2.number("a", 0, 10);
  expect_refused([&] { r2.finish(); }, "f.yaml", "zz", {"unknown key; allowed here: a"});
}

}  // namespace
}  // namespace auvdx
