target_sources(kplan_core PRIVATE
  work_budget.cc)
