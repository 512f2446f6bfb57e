#include "server/table_info.h"

namespace kplan::server {

void FillTableInfo(const CtmTable& table, v1::TableInfo* info) {
  info->set_name(table.name());
  info->set_alphabet(table.alphabet());
  info->set_max_length(table.max_length());
  info->set_rows(table.rows());
  for (int n = 1; n <= table.max_length(); ++n) {
    info->add_rows_per_length(table.rows(n));
  }
  const CtmProvenance& p = table.provenance();
  v1::TableProvenance* out = info->mutable_provenance();
  out->set_method(p.method);
  out->set_states(p.states);
  out->set_symbols(p.symbols);
  out->set_samples(p.samples);
  out->set_halting(p.halting);
  out->set_step_limit(p.step_limit);
  out->set_seed(p.seed);
  out->set_source(p.source);
}

}  // namespace kplan::server
