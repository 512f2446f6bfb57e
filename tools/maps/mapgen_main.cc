// kplan-mapgen: writes a generated grid map as a MovingAI .map file and,
// optionally, random start/goal problems on it as a .scen file.
//
//   kplan-mapgen --kind maze|rooms|random|open --width W --height H
//       --seed S --out FILE.map [--scen FILE.scen --problems N
//       --scen_seed S2] [--corridor_width C] [--room_size R]
//       [--obstacle_probability P] [--border]
//
// The .scen's optimal length is the octile length (8-connected moves that
// never cut a corner, diagonals cost sqrt 2), as in MovingAI's own files;
// the problems' 4-connected move counts are what kplan plans with
// (core/maps/grid_paths.h). Same flags, same files. Exit status: 0 on
// success, 1 when a file cannot be written, 2 for a usage error.
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include "absl/flags/flag.h"
#include "absl/flags/parse.h"
#include "absl/flags/usage.h"
#include "absl/status/statusor.h"
#include "core/maps/movingai.h"
#include "tools/maps/map_generators.h"

ABSL_FLAG(std::string, kind, "maze", "maze, rooms, random or open");
ABSL_FLAG(int, width, 256, "map width (columns)");
ABSL_FLAG(int, height, 256, "map height (rows)");
ABSL_FLAG(uint64_t, seed, 1, "seed of the map");
ABSL_FLAG(std::string, out, "", "the .map file to write (required)");
ABSL_FLAG(int, corridor_width, 1, "maze: corridor width in cells");
ABSL_FLAG(int, room_size, 15, "rooms: interior side of a room in cells");
ABSL_FLAG(double, obstacle_probability, 0.2,
          "random: probability that a cell is blocked");
ABSL_FLAG(int, keep_free_radius, 2,
          "random: the squares of this radius around (1,1) and (W,H) stay "
          "free");
ABSL_FLAG(bool, border, false, "open: a 1-cell wall around the map");
ABSL_FLAG(std::string, scen, "", "also write this .scen file");
ABSL_FLAG(int, problems, 100, "number of problems in --scen");
ABSL_FLAG(uint64_t, scen_seed, 1, "seed of the problems in --scen");
ABSL_FLAG(std::string, map_name, "",
          "map name in --scen (default: --out's file name)");

namespace {

bool WriteFile(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << text;
  out.close();
  if (!out) {
    std::fprintf(stderr, "kplan-mapgen: cannot write %s\n", path.c_str());
    return false;
  }
  return true;
}

int Usage(const std::string& message) {
  std::fprintf(stderr, "kplan-mapgen: %s\n", message.c_str());
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  absl::SetProgramUsageMessage(
      "writes a generated grid map (MovingAI .map) and random problems "
      "(.scen).\n"
      "  kplan-mapgen --kind maze|rooms|random|open --width W --height H "
      "--seed S --out FILE.map [--scen FILE.scen --problems N --scen_seed "
      "S2]");
  std::vector<char*> positional = absl::ParseCommandLine(argc, argv);
  if (positional.size() > 1) {
    return Usage(std::string("unexpected argument ") + positional[1]);
  }
  const std::string out = absl::GetFlag(FLAGS_out);
  if (out.empty()) return Usage("--out is required");
  absl::StatusOr<kplan::mapgen::MapKind> kind =
      kplan::mapgen::ParseMapKind(absl::GetFlag(FLAGS_kind));
  if (!kind.ok()) return Usage(std::string(kind.status().message()));
  kplan::mapgen::MapOptions options;
  options.kind = *kind;
  options.width = absl::GetFlag(FLAGS_width);
  options.height = absl::GetFlag(FLAGS_height);
  options.seed = absl::GetFlag(FLAGS_seed);
  options.corridor_width = absl::GetFlag(FLAGS_corridor_width);
  options.room_size = absl::GetFlag(FLAGS_room_size);
  options.obstacle_probability = absl::GetFlag(FLAGS_obstacle_probability);
  options.keep_free_radius = absl::GetFlag(FLAGS_keep_free_radius);
  options.border = absl::GetFlag(FLAGS_border);
  const int problems = absl::GetFlag(FLAGS_problems);
  if (problems < 1) {
    return Usage("--problems must be >= 1, got " + std::to_string(problems));
  }
  absl::StatusOr<kplan::GridMap> map = kplan::mapgen::GenerateMap(options);
  if (!map.ok()) return Usage(std::string(map.status().message()));
  if (!WriteFile(out, kplan::FormatMovingAiMap(*map))) return 1;

  const std::string scen = absl::GetFlag(FLAGS_scen);
  if (scen.empty()) return 0;
  std::string name = absl::GetFlag(FLAGS_map_name);
  if (name.empty()) {
    const size_t slash = out.find_last_of('/');
    name = slash == std::string::npos ? out : out.substr(slash + 1);
  }
  const std::vector<kplan::mapgen::MapProblem> list =
      kplan::mapgen::RandomProblems(*map, problems,
                                    absl::GetFlag(FLAGS_scen_seed));
  if (list.empty()) {
    std::fprintf(stderr,
                 "kplan-mapgen: the map has no two connected free cells; "
                 "no problems written\n");
    return 1;
  }
  return WriteFile(scen, kplan::mapgen::FormatScenarios(*map, name, list)) ? 0
                                                                           : 1;
}
