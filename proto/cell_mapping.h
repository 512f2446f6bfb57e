// ToProto(Cell): a core cell (1-based, x = column, y = row) as a
// kplan.v1.Cell, the one conversion the server and the CLI both write.
// Header-only, so that neither core (no protobuf) nor kplan_proto (no core)
// links the other. Found by argument-dependent lookup from any namespace.
#ifndef KPLAN_PROTO_CELL_MAPPING_H_
#define KPLAN_PROTO_CELL_MAPPING_H_

#include "core/automaton/grid_world.h"
#include "kplan/v1/automaton.pb.h"

namespace kplan {

inline v1::Cell ToProto(Cell cell) {
  v1::Cell out;
  out.set_x(cell.x);
  out.set_y(cell.y);
  return out;
}

}  // namespace kplan

#endif  // KPLAN_PROTO_CELL_MAPPING_H_
