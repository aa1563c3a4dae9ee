# Firmware: pure C11. The core and application build unchanged for the host (SIL, plant in-process
# mode, tests) and for the Cortex-M4 target; only firmware/port/<platform> differs.

# Stricter warnings for every firmware target: link this INTERFACE target.
add_library(seat_fw_flags INTERFACE)
target_compile_options(seat_fw_flags INTERFACE
  $<$<COMPILE_LANGUAGE:C>:-Wconversion -Wsign-conversion -Wshadow -Wstrict-prototypes -Wmissing-prototypes>)

foreach(sub core protocol app)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${sub}/CMakeLists.txt)
    add_subdirectory(${sub})
  endif()
endforeach()

# Platform ports: host for the SIL; the cross build picks its MCU/emulator ports.
if(CMAKE_CROSSCOMPILING)
  file(GLOB _ports LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/port/*)
  foreach(p ${_ports})
    if(NOT p MATCHES "/host$" AND EXISTS ${p}/CMakeLists.txt)
      add_subdirectory(${p})
    endif()
  endforeach()
elseif(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/port/host/CMakeLists.txt)
  add_subdirectory(port/host)
endif()
