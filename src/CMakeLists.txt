# One library per stage; src/<stage>/ mirrors include/icutter/. Each stage links only what
# it needs, so a stage builds and tests on its own.
function(icutter_stage name)
  cmake_parse_arguments(ARG "" "" "DEPS" ${ARGN})
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${name}/*.cpp)
  if(NOT sources)  # a stage not written yet
    add_library(icutter_${name} INTERFACE)
    target_include_directories(icutter_${name} INTERFACE ${PROJECT_SOURCE_DIR}/include)
    target_link_libraries(icutter_${name} INTERFACE ${ARG_DEPS})
    return()
  endif()
  add_library(icutter_${name} STATIC ${sources})
  target_include_directories(icutter_${name} PUBLIC ${PROJECT_SOURCE_DIR}/include)
  target_compile_options(icutter_${name} PRIVATE -Wall -Wextra)
  target_link_libraries(icutter_${name} PUBLIC ${ARG_DEPS})
endfunction()

icutter_stage(mesh DEPS Eigen3::Eigen)
icutter_stage(io DEPS icutter_mesh CGAL::CGAL)
icutter_stage(geometry DEPS icutter_mesh TBB::tbb)
icutter_stage(field DEPS icutter_mesh CHOLMOD::CHOLMOD TBB::tbb)
icutter_stage(stroke DEPS icutter_geometry icutter_field embree nlohmann_json::nlohmann_json)
icutter_stage(cut DEPS icutter_geometry Boost::headers TBB::tbb)
icutter_stage(session DEPS icutter_io icutter_stroke icutter_cut icutter_field icutter_geometry nlohmann_json::nlohmann_json)
icutter_stage(eval DEPS icutter_session TBB::tbb PNG::PNG)

add_library(icutter INTERFACE)
target_link_libraries(icutter INTERFACE icutter_session)
