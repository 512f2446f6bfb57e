// Describes core CTM tables as kplan.v1.TableInfo messages.
#ifndef KPLAN_SERVER_TABLE_INFO_H_
#define KPLAN_SERVER_TABLE_INFO_H_

#include "core/complexity/ctm_table.h"
#include "kplan/v1/complexity.pb.h"

namespace kplan::server {

void FillTableInfo(const CtmTable& table, v1::TableInfo* info);

}  // namespace kplan::server

#endif  // KPLAN_SERVER_TABLE_INFO_H_
