#include "core/maps/movingai.h"

#include <cstdint>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace kplan {
namespace {

using ::testing::HasSubstr;
using ::testing::StartsWith;

constexpr int64_t kCap = 1 << 20;

// The message of a map that must be refused, checked to be INVALID_ARGUMENT.
std::string MapError(const std::string& text, int64_t max_cells = kCap) {
  absl::StatusOr<GridMap> map = ParseMovingAiMap(text, max_cells);
  EXPECT_FALSE(map.ok()) << text;
  if (map.ok()) return "";
  EXPECT_EQ(map.status().code(), absl::StatusCode::kInvalidArgument);
  return std::string(map.status().message());
}

std::string ScenError(const std::string& text) {
  absl::StatusOr<std::vector<Scenario>> s = ParseMovingAiScenarios(text);
  EXPECT_FALSE(s.ok()) << text;
  if (s.ok()) return "";
  EXPECT_EQ(s.status().code(), absl::StatusCode::kInvalidArgument);
  return std::string(s.status().message());
}

TEST(MovingAiMapTest, ParsesEveryCharacterClass) {
  // Row 1 holds the passable characters, row 2 the blocked ones.
  absl::StatusOr<GridMap> map = ParseMovingAiMap(
      "type octile\nheight 3\nwidth 4\nmap\n"
      ".GS.\n"
      "@OTW\n"
      "..@.\n",
      kCap);
  ASSERT_TRUE(map.ok()) << map.status();
  EXPECT_EQ(map->width, 4);
  EXPECT_EQ(map->height, 3);
  // 1-based, row-major.
  EXPECT_EQ(map->obstacles,
            (std::vector<Cell>{{1, 2}, {2, 2}, {3, 2}, {4, 2}, {3, 3}}));
}

TEST(MovingAiMapTest, HeaderVariants) {
  const std::vector<Cell> expected = {{2, 1}};
  for (const std::string& text : {
           // width before height
           std::string("type octile\nwidth 3\nheight 2\nmap\n.@.\n...\n"),
           // \r\n line ends
           std::string(
               "type octile\r\nheight 2\r\nwidth 3\r\nmap\r\n.@.\r\n...\r\n"),
           // no final newline
           std::string("type octile\nheight 2\nwidth 3\nmap\n.@.\n..."),
           // trailing empty lines, in both line-end styles
           std::string("type octile\nheight 2\nwidth 3\nmap\n.@.\n...\n\n\n"),
           std::string("type octile\nheight 2\nwidth 3\nmap\n.@.\n...\r\n\r\n"),
           // extra spaces or a tab between keyword and value
           std::string("type  octile\nheight\t2\nwidth 3 \nmap\n.@.\n...\n"),
       }) {
    absl::StatusOr<GridMap> map = ParseMovingAiMap(text, kCap);
    ASSERT_TRUE(map.ok()) << map.status() << "\n" << text;
    EXPECT_EQ(map->width, 3);
    EXPECT_EQ(map->height, 2);
    EXPECT_EQ(map->obstacles, expected);
  }
}

TEST(MovingAiMapTest, HeaderErrorsNameTheLine) {
  struct Case {
    std::string text;
    std::string message;
  };
  const std::vector<Case> cases = {
      {"", "map line 1: expected \"type octile\", got end of file"},
      {"height 2\nwidth 2\nmap\n..\n..\n",
       "map line 1: expected \"type octile\", got \"height 2\""},
      {"type octile 8\nheight 2\nwidth 2\nmap\n..\n..\n",
       "map line 1: expected \"type octile\", got \"type octile 8\""},
      {"\ntype octile\nheight 2\nwidth 2\nmap\n..\n..\n",
       "map line 1: expected \"type octile\", got \"\""},
      {"type octile\nheight 2 3\nwidth 2\nmap\n..\n..\n",
       "map line 2: expected \"height H\" or \"width W\", got \"height 2 "
       "3\""},
      {"type tile\nheight 2\nwidth 2\nmap\n..\n..\n",
       "map line 1: map type must be \"octile\", got \"tile\""},
      {"type octile\n",
       "map line 2: expected \"height H\" or \"width W\", got end of file"},
      {"type octile\nheight 2\n",
       "map line 3: expected \"width W\", got end of file"},
      {"type octile\nheight 2\nwidth 2\n",
       "map line 4: expected \"map\", got end of file"},
      {"type octile\nheight 2\nmap\n..\n..\n",
       "map line 3: expected \"width W\", got \"map\""},
      {"type octile\nwidth 2\nmap\n..\n..\n",
       "map line 3: expected \"height H\", got \"map\""},
      {"type octile\nheight 2\nheight 2\nwidth 2\nmap\n..\n..\n",
       "map line 3: height given twice (first on line 2)"},
      {"type octile\nheight 2\nwidth 2\nwidth 2\nmap\n..\n..\n",
       "map line 4: width given twice (first on line 3)"},
      {"type octile\nheight 2\nwidth 2\nmapx\n..\n..\n",
       "map line 4: expected \"map\", got \"mapx\""},
      {"type octile\nsize 2\nwidth 2\nmap\n..\n..\n",
       "map line 2: expected \"height H\" or \"width W\", got \"size 2\""},
      {"type octile\nheight\nwidth 2\nmap\n",
       "map line 2: expected \"height H\" or \"width W\", got \"height\""},
      {"type octile\nheight two\nwidth 2\nmap\n",
       "map line 2: height must be an integer in 1..2147483647, got \"two\""},
      {"type octile\nheight 2\nwidth 0\nmap\n",
       "map line 3: width must be an integer in 1..2147483647, got \"0\""},
      {"type octile\nheight -4\nwidth 2\nmap\n",
       "map line 2: height must be an integer in 1..2147483647, got \"-4\""},
      {"type octile\nheight 2\nwidth 99999999999999999999999\nmap\n",
       "map line 3: width must be an integer in 1..2147483647, got "
       "\"99999999999999999999999\""},
      {"type octile\nheight 2\nwidth 2147483648\nmap\n",
       "map line 3: width must be an integer in 1..2147483647, got "
       "\"2147483648\""},
      {"type octile\nheight 2\nwidth 1.5\nmap\n",
       "map line 3: width must be an integer in 1..2147483647, got \"1.5\""},
  };
  for (const Case& c : cases) {
    EXPECT_EQ(MapError(c.text), c.message) << c.text;
  }
}

TEST(MovingAiMapTest, RowErrorsNameLineAndColumn) {
  const std::string header = "type octile\nheight 3\nwidth 4\nmap\n";
  EXPECT_EQ(MapError(header + "....\n..x.\n....\n"),
            "map line 6 column 3: unknown character \"x\" (0x78), expected one "
            "of . G S (passable) or @ O T W (blocked)");
  EXPECT_THAT(MapError(header + "....\n....\n...\t\n"),
              StartsWith("map line 7 column 4: unknown character \"\\t\" "
                         "(0x09)"));
  EXPECT_THAT(MapError(header + std::string("..\0.\n....\n....\n", 15)),
              StartsWith("map line 5 column 3: unknown character \"\\x00\" "
                         "(0x00)"));
  EXPECT_THAT(MapError(header + "....\n..\xff.\n....\n"),
              StartsWith("map line 6 column 3: unknown character \"\\xff\" "
                         "(0xff)"));
  // A lone \r inside a row is not a line end.
  EXPECT_THAT(MapError(header + "..\r.\n....\n....\n"),
              StartsWith("map line 5 column 3: unknown character \"\\r\""));
  EXPECT_EQ(MapError(header + "....\n...\n....\n"),
            "map line 6: row 2 has 3 characters, header says width 4");
  EXPECT_EQ(MapError(header + "....\n.....\n....\n"),
            "map line 6: row 2 has 5 characters, header says width 4");
  // An empty line among the rows is a short row, not the end of the map.
  EXPECT_EQ(MapError(header + "....\n\n....\n"),
            "map line 6: row 2 has 0 characters, header says width 4");
  EXPECT_EQ(MapError(header + "....\n....\n"),
            "map line 7: map has 2 rows, header says height 3");
  EXPECT_EQ(MapError(header + "....\n....\n\n\n"),
            "map line 7: map has 2 rows, header says height 3");
  EXPECT_EQ(MapError(header),
            "map line 5: map has 0 rows, header says height 3");
  EXPECT_EQ(MapError(header + "....\n....\n....\n....\n"),
            "map line 8: expected only empty lines after the 3 rows of the "
            "map, got \"....\"");
  EXPECT_EQ(MapError(header + "....\n....\n....\n\nend\n"),
            "map line 9: expected only empty lines after the 3 rows of the "
            "map, got \"end\"");
  // \r\n rows are measured without the \r.
  EXPECT_EQ(MapError("type octile\r\nheight 1\r\nwidth 2\r\nmap\r\n...\r\n"),
            "map line 5: row 1 has 3 characters, header says width 2");
}

TEST(MovingAiMapTest, MaxCellsIsCheckedFromTheHeader) {
  const std::string map = "type octile\nheight 3\nwidth 4\nmap\n";
  const std::string rows = "....\n....\n....\n";
  EXPECT_TRUE(ParseMovingAiMap(map + rows, 12).ok());
  EXPECT_EQ(MapError(map + rows, 11),
            "map line 3: width * height must be <= 11, got 4 * 3 = 12 cells");
  EXPECT_EQ(
      ParseMovingAiMap(map + rows, 11, "the caller's cap").status().message(),
      "map line 3: width * height must be <= 11 (the caller's cap), got "
      "4 * 3 = 12 cells");
  // Refused from the header alone: the rows are never read.
  EXPECT_EQ(
      MapError("type octile\nwidth 2147483647\nheight 2147483647\nmap\n", kCap),
      "map line 3: width * height must be <= 1048576, got "
      "2147483647 * 2147483647 = 4611686014132420609 cells");
  EXPECT_THAT(MapError(map + rows, 0), HasSubstr("must be <= 0, got"));
}

TEST(MovingAiMapTest, FormatRoundTrips) {
  GridMap map;
  map.width = 5;
  map.height = 3;
  map.obstacles = {{1, 1}, {5, 1}, {3, 2}, {2, 3}};
  const std::string text = FormatMovingAiMap(map);
  EXPECT_EQ(text,
            "type octile\nheight 3\nwidth 5\nmap\n"
            "@...@\n"
            "..@..\n"
            ".@...\n");
  absl::StatusOr<GridMap> parsed = ParseMovingAiMap(text, kCap);
  ASSERT_TRUE(parsed.ok()) << parsed.status();
  EXPECT_EQ(parsed->width, 5);
  EXPECT_EQ(parsed->height, 3);
  EXPECT_EQ(parsed->obstacles, map.obstacles);
  // Formatting a parsed map gives the canonical text back: every blocked
  // character becomes '@', every passable one '.'.
  absl::StatusOr<GridMap> other = ParseMovingAiMap(
      "type octile\nwidth 3\nheight 2\nmap\nGTS\r\nW.O\r\n", kCap);
  ASSERT_TRUE(other.ok()) << other.status();
  EXPECT_EQ(FormatMovingAiMap(*other),
            "type octile\nheight 2\nwidth 3\nmap\n.@.\n@.@\n");
}

TEST(MovingAiScenarioTest, ParsesAndConvertsToOneBased) {
  absl::StatusOr<std::vector<Scenario>> s = ParseMovingAiScenarios(
      "version 1\n"
      "0\tarena.map\t49\t49\t1\t11\t1\t12\t1\n"
      "\n"
      "3 maps/dao/arena.map 49 49 0 0 48 48 70.71067812\r\n");
  ASSERT_TRUE(s.ok()) << s.status();
  ASSERT_EQ(s->size(), 2u);
  const Scenario& a = (*s)[0];
  EXPECT_EQ(a.line, 2);
  EXPECT_EQ(a.bucket, 0);
  EXPECT_EQ(a.map_name, "arena.map");
  EXPECT_EQ(a.map_width, 49);
  EXPECT_EQ(a.map_height, 49);
  EXPECT_EQ(a.start, (Cell{2, 12}));
  EXPECT_EQ(a.goal, (Cell{2, 13}));
  EXPECT_EQ(a.optimal_length, 1.0);
  const Scenario& b = (*s)[1];
  EXPECT_EQ(b.line, 4);  // the empty line 3 is skipped
  EXPECT_EQ(b.bucket, 3);
  EXPECT_EQ(b.map_name, "maps/dao/arena.map");
  EXPECT_EQ(b.start, (Cell{1, 1}));
  EXPECT_EQ(b.goal, (Cell{49, 49}));
  EXPECT_DOUBLE_EQ(b.optimal_length, 70.71067812);

  for (const char* version : {"version 1.0\n", "version 1.00\r\n"}) {
    absl::StatusOr<std::vector<Scenario>> empty =
        ParseMovingAiScenarios(version);
    ASSERT_TRUE(empty.ok()) << empty.status();
    EXPECT_TRUE(empty->empty());
  }
}

TEST(MovingAiScenarioTest, ErrorsNameTheLine) {
  EXPECT_EQ(ScenError(""),
            "scen line 1: expected \"version 1\" (or \"version 1.0\"), got end "
            "of file");
  EXPECT_EQ(ScenError("version 2\n"),
            "scen line 1: expected \"version 1\" (or \"version 1.0\"), got "
            "\"version 2\"");
  EXPECT_EQ(ScenError("0 a.map 4 4 0 0 1 1 1\n"),
            "scen line 1: expected \"version 1\" (or \"version 1.0\"), got "
            "\"0 a.map 4 4 0 0 1 1 1\"");
  const std::string v = "version 1\n0 a.map 4 4 0 0 1 1 1\n";
  EXPECT_EQ(ScenError(v + "0 a.map 4 4 0 0 1 1\n"),
            "scen line 3: expected 9 fields (bucket, map, map width, map "
            "height, start x, start y, goal x, goal y, optimal length), got 8");
  EXPECT_THAT(ScenError(v + "0 my map.map 4 4 0 0 1 1 1\n"),
              StartsWith("scen line 3: expected 9 fields"));
  EXPECT_THAT(ScenError(v + "\n\n0 a.map 4 4 0 0 1 1 1 " +
                        std::string(100000, 'x') + " y z\n"),
              HasSubstr("scen line 5: expected 9 fields (bucket, map, map "
                        "width, map height, start x, start y, goal x, goal y, "
                        "optimal length), got more"));
  EXPECT_EQ(ScenError(v + "0 a.map 4 3 4 0 1 1 1\n"),
            "scen line 3: start x must be in 0..3, got 4");
  EXPECT_EQ(ScenError(v + "0 a.map 4 3 0 3 1 1 1\n"),
            "scen line 3: start y must be in 0..2, got 3");
  EXPECT_EQ(ScenError(v + "0 a.map 4 3 0 0 -1 1 1\n"),
            "scen line 3: goal x must be in 0..3, got -1");
  EXPECT_EQ(ScenError(v + "0 a.map 4 3 0 0 1 9 1\n"),
            "scen line 3: goal y must be in 0..2, got 9");
  EXPECT_EQ(ScenError(v + "0 a.map 0 3 0 0 1 1 1\n"),
            "scen line 3: map width must be in 1..2147483647, got 0");
  EXPECT_EQ(ScenError(v + "0 a.map 4 x 0 0 1 1 1\n"),
            "scen line 3: map height must be an integer, got \"x\"");
  EXPECT_EQ(ScenError(v + "b a.map 4 4 0 0 1 1 1\n"),
            "scen line 3: bucket must be an integer, got \"b\"");
  EXPECT_EQ(ScenError(v + "0 a.map 4 4 0 0 1 1 nan\n"),
            "scen line 3: optimal length must be a finite number >= 0, got "
            "\"nan\"");
  EXPECT_EQ(ScenError(v + "0 a.map 4 4 0 0 1 1 -2\n"),
            "scen line 3: optimal length must be a finite number >= 0, got "
            "\"-2\"");
}

}  // namespace
}  // namespace kplan
