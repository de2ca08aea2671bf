# each benchmark or tool adds itself in its own fragment, tools/<name>.cmake
file(GLOB COLONSIM_TOOL_FRAGMENTS ${CMAKE_CURRENT_SOURCE_DIR}/*.cmake)
list(SORT COLONSIM_TOOL_FRAGMENTS)
foreach(fragment ${COLONSIM_TOOL_FRAGMENTS})
  include(${fragment})
endforeach()
