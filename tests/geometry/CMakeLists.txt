colonsim_add_test(geometry_test
  SOURCES colon_test.cc generator_test.cc generator_realistic_test.cc io_test.cc stats_test.cc shape_stats_test.cc intake_test.cc surface_index_test.cc insufflate_test.cc
          generator_tube_test.cc generator_layout_test.cc
  DEPS colonsim_geometry)
# generator_tube_test and generator_layout_test check the path steps and the route, whose headers are private to src/geometry
target_include_directories(geometry_test PRIVATE ${COLONSIM_ROOT}/src/geometry)
