# rcbc_scr: the TORCS robot module (GPL-2.0-or-later, see LICENSE). Built only when
# RCBC_TORCS_HEADERS points at the TORCS 1.3.7 sources (scripts/fetch_torcs_headers).
set(RCBC_TORCS_LIB_DIR "/usr/lib/x86_64-linux-gnu/torcs/lib" CACHE PATH
    "Directory of Debian's TORCS libraries (libtgf.so, librobottools.so)")

foreach(h src/interfaces/robot.h src/libs/tgf/tgf.h src/libs/robottools/robottools.h include/tmath/linalg_t.h)
  if(NOT EXISTS "${RCBC_TORCS_HEADERS}/${h}")
    message(FATAL_ERROR "rcbc: ${RCBC_TORCS_HEADERS}/${h} is missing; run scripts/fetch_torcs_headers "
                        "(RCBC_TORCS_HEADERS must be the directory it fills)")
  endif()
endforeach()
foreach(l tgf robottools)
  if(NOT EXISTS "${RCBC_TORCS_LIB_DIR}/lib${l}.so")
    message(FATAL_ERROR "rcbc: ${RCBC_TORCS_LIB_DIR}/lib${l}.so is missing; install the Debian package torcs "
                        "or set RCBC_TORCS_LIB_DIR")
  endif()
endforeach()
find_path(RCBC_PLIB_INCLUDE_DIR plib/sg.h)
if(NOT RCBC_PLIB_INCLUDE_DIR)
  message(FATAL_ERROR "rcbc: <plib/sg.h> not found; install the Debian package libplib-dev")
endif()

# Where TORCS will find the module: an overlay lib dir links <dir>/drivers/rcbc_scr.
if(CATKIN_DEVEL_PREFIX)
  set(RCBC_TORCS_MODULE_BUILD_DIR "${CATKIN_DEVEL_PREFIX}/lib/rcbc/torcs")
else()
  set(RCBC_TORCS_MODULE_BUILD_DIR "${CMAKE_BINARY_DIR}/torcs")
endif()
# lib/rcbc/torcs in both layouts (catkin's package lib destination is plain lib/).
set(RCBC_TORCS_MODULE_INSTALL_REL lib/rcbc/torcs)
set(RCBC_TORCS_MODULE_INSTALL_DIR "${CMAKE_INSTALL_PREFIX}/${RCBC_TORCS_MODULE_INSTALL_REL}")

# The SCR codec is compiled in, so the module parses SCR exactly like the clients do.
add_library(rcbc_scr MODULE rcbc_scr.cpp ${PROJECT_SOURCE_DIR}/src/core/torcs/scr_codec.cpp)
set_target_properties(rcbc_scr PROPERTIES
  PREFIX ""
  LIBRARY_OUTPUT_DIRECTORY "${RCBC_TORCS_MODULE_BUILD_DIR}/drivers/rcbc_scr"
  CXX_VISIBILITY_PRESET hidden
  VISIBILITY_INLINES_HIDDEN ON)
target_include_directories(rcbc_scr SYSTEM PRIVATE
  ${RCBC_TORCS_HEADERS}/src/interfaces
  ${RCBC_TORCS_HEADERS}/src/libs/tgf
  ${RCBC_TORCS_HEADERS}/src/libs/robottools
  ${RCBC_TORCS_HEADERS}/src/linux
  ${RCBC_TORCS_HEADERS}/include
  ${RCBC_PLIB_INCLUDE_DIR})
target_include_directories(rcbc_scr PRIVATE ${PROJECT_SOURCE_DIR}/include ${CMAKE_CURRENT_SOURCE_DIR})
# -L/-l rather than full paths: Debian's libtgf.so has no SONAME, and torcs-bin runs with
# LD_LIBRARY_PATH=<TORCS lib dir>, which resolves these at load time.
target_link_directories(rcbc_scr PRIVATE ${RCBC_TORCS_LIB_DIR})
target_link_libraries(rcbc_scr PRIVATE robottools tgf ${CMAKE_DL_LIBS})
target_link_options(rcbc_scr PRIVATE -Wl,--no-undefined -Wl,--allow-shlib-undefined)
# torcs-bin is not built with sanitizers and cannot load a module that needs the ASan
# runtime ("ASan runtime does not come first"), so RCBC_SANITIZE builds leave the module out.
if(RCBC_SANITIZE)
  target_compile_options(rcbc_scr PRIVATE -fno-sanitize=all)
  target_link_options(rcbc_scr PRIVATE -fno-sanitize=all)
endif()
rcbc_warnings(rcbc_scr)

install(TARGETS rcbc_scr LIBRARY DESTINATION ${RCBC_TORCS_MODULE_INSTALL_REL}/drivers/rcbc_scr)

# TorcsLauncher (core) looks for the module in these directories (torcs_launcher.h).
# So do its race templates (config/torcs, installed with the package's config/).
target_compile_definitions(rcbc_core PRIVATE
  RCBC_TORCS_MODULE_BUILD_DIR="${RCBC_TORCS_MODULE_BUILD_DIR}"
  RCBC_TORCS_MODULE_INSTALL_DIR="${RCBC_TORCS_MODULE_INSTALL_DIR}"
  RCBC_TORCS_CONFIG_SOURCE_DIR="${PROJECT_SOURCE_DIR}/config/torcs"
  RCBC_TORCS_CONFIG_INSTALL_DIR="${CMAKE_INSTALL_PREFIX}/share/rcbc/config/torcs")
# Whoever builds the core (and its tests) gets a module that matches the sources.
add_dependencies(rcbc_core rcbc_scr)
