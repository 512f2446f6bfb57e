target_sources(kplan_cache PRIVATE cache_key.cc)
target_link_libraries(kplan_cache PUBLIC absl::flat_hash_map absl::statusor
  absl::strings absl::time)
