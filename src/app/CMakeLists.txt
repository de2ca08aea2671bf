colonsim_add_module(app SOURCES cmd_colons.cc
                    DEPS colonsim_geometry CLI11::CLI11)
add_executable(colonsim main.cc)
target_link_libraries(colonsim PRIVATE colonsim_app)
