# One file per command; each registers itself (command.h), so new commands need no edit here.
file(GLOB MVS_COMMAND_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
list(FILTER MVS_COMMAND_SOURCES EXCLUDE REGEX "_test\\.cc$")
add_executable(colmap_pointmvsnet ${MVS_COMMAND_SOURCES})
target_include_directories(colmap_pointmvsnet PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(colmap_pointmvsnet PRIVATE mvs_colmap_formats mvs_view_selection mvs_fusion_bridge mvs_evaluation mvs_synthetic mvs_pointmvsnet Boost::program_options)
