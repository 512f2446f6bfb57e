// CtmTableSet: the named CTM tables a process serves, loaded once.
//
// Tables are added at start-up (a directory of .kctm/.tsv files and single
// files) and then only read: after loading, const methods are safe to call
// from any number of threads, and the tables it hands out are immutable.
#ifndef KPLAN_CORE_COMPLEXITY_CTM_TABLE_SET_H_
#define KPLAN_CORE_COMPLEXITY_CTM_TABLE_SET_H_

#include <map>
#include <memory>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "core/complexity/ctm_table.h"

namespace kplan {

class CtmTableSet {
 public:
  // Loads every *.kctm and *.tsv file of `dir` (not recursive): decoded on
  // parallel threads, added in name order. NOT_FOUND if the directory does
  // not exist.
  absl::Status AddDirectory(const std::string& dir);
  // Loads one file; ALREADY_EXISTS if a table of the same name is loaded
  // (the message names both files).
  absl::Status AddFile(const std::string& path);
  absl::Status Add(std::shared_ptr<const CtmTable> table);

  // nullptr if there is no table of that name.
  std::shared_ptr<const CtmTable> Find(const std::string& name) const;
  // All tables, sorted by name.
  std::vector<std::shared_ptr<const CtmTable>> List() const;
  // "a, b, c": for error messages.
  std::string Names() const;
  bool empty() const { return tables_.empty(); }
  size_t size() const { return tables_.size(); }

 private:
  // `path`: the file the table came from, empty if none.
  absl::Status Add(std::shared_ptr<const CtmTable> table,
                   const std::string& path);

  std::map<std::string, std::shared_ptr<const CtmTable>> tables_;
  // Name -> the file it was loaded from, for tables loaded from a file.
  std::map<std::string, std::string> files_;
};

}  // namespace kplan

#endif  // KPLAN_CORE_COMPLEXITY_CTM_TABLE_SET_H_
