colonsim_add_module(geometry SOURCES colon.cc generator.cc generator_realistic.cc generator_stretch.cc generator_layout.cc generator_tube.cc io.cc stats.cc shape_stats.cc intake.cc cgal_repair.cc surface_index.cc insufflate.cc insufflate_gaps.cc
                    DEPS colonsim_common Eigen3::Eigen)
# CGAL (header-only, GMP and MPFR under it) serves the mesh repair alone
find_package(CGAL REQUIRED)
target_link_libraries(colonsim_geometry PRIVATE assimp::assimp CGAL::CGAL)
