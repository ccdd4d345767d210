# One library per part (a folder of core/ or server/), with the parts it may use declared:
#   hdrcast_part(NAME ROOT SOURCES... [DEPENDS PART...] [LIBS TARGET...])
# makes hdrcast_NAME from ROOT/NAME/ (an INTERFACE library when it has no sources), linked to
# the parts it DEPENDS on, and records the edge list; hdrcast_check_parts() then writes it to
# the build tree and adds a build step (tools/check_parts.py) that fails when a file includes a
# header of a part its own part does not declare, directly or through its dependencies.
set_property(GLOBAL PROPERTY HDRCAST_PARTS "")

function(hdrcast_part name root)
  cmake_parse_arguments(PARSE_ARGV 2 P "" "" "SOURCES;DEPENDS;LIBS")
  set(target hdrcast_${name})
  set(deps "")
  foreach(d IN LISTS P_DEPENDS)
    list(APPEND deps hdrcast_${d})
  endforeach()
  if(P_SOURCES)
    add_library(${target} STATIC ${P_SOURCES})
    target_include_directories(${target} PUBLIC ${root})
    target_link_libraries(${target} PUBLIC ${deps} ${P_LIBS} hdrcast_options PRIVATE hdrcast_warnings)
  else()
    add_library(${target} INTERFACE)
    target_include_directories(${target} INTERFACE ${root})
    target_link_libraries(${target} INTERFACE ${deps} ${P_LIBS} hdrcast_options)
  endif()
  file(RELATIVE_PATH folder ${PROJECT_SOURCE_DIR} ${root}/${name})
  string(REPLACE ";" "," deps_text "${P_DEPENDS}")
  set_property(GLOBAL APPEND PROPERTY HDRCAST_PARTS "${folder}:${name}:${deps_text}")
endfunction()

function(hdrcast_check_parts)
  get_property(parts GLOBAL PROPERTY HDRCAST_PARTS)
  string(REPLACE ";" "\n" lines "${parts}")
  file(WRITE ${CMAKE_BINARY_DIR}/parts.txt "${lines}\n")
  find_package(Python3 REQUIRED COMPONENTS Interpreter)
  add_custom_target(hdrcast_part_edges ALL
    COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/tools/check_parts.py
            ${CMAKE_BINARY_DIR}/parts.txt ${PROJECT_SOURCE_DIR}
    COMMENT "Checking that every #include follows the declared parts"
    VERBATIM)
endfunction()
