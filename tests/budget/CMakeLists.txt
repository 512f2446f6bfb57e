kplan_add_test(budget_test
  SOURCES
    budgeted_sort_test.cc
    work_budget_test.cc)
