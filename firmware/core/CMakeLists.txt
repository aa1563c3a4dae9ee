# Fuzzy controller core. Every checked-in spec firmware/config/<stem>.fcl has its GENERATED
# tables in tables/<stem>/fuzzy_tables.{h,c} (tools/fuzzygen; the ctest fuzzygen_tables_fresh fails when any
# is stale). The cache variable SEAT_FUZZY_SPEC picks the spec the firmware image (and every target that
# links fuzzy_core / fuzzy_ref / seat_ecu_app) is built from:
#   cmake --preset cortex-m4 -DSEAT_FUZZY_SPEC=seat_fuzzy_tuned_sas_qzss
# Each spec also gets its own fuzzy_core_<stem> (and fuzzy_ref_<stem> on the host) for the per-spec tests.
file(GLOB _seat_fcls CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/firmware/config/*.fcl)
set(SEAT_FUZZY_SPECS "")
foreach(_f ${_seat_fcls})
  get_filename_component(_stem ${_f} NAME_WE)
  list(APPEND SEAT_FUZZY_SPECS ${_stem})
endforeach()
list(SORT SEAT_FUZZY_SPECS)
set(SEAT_FUZZY_SPECS ${SEAT_FUZZY_SPECS} CACHE INTERNAL "the checked-in controller specs (firmware/config/*.fcl)")
set(SEAT_FUZZY_SPEC "seat_fuzzy" CACHE STRING
    "controller spec the firmware is built from: the stem of a firmware/config/*.fcl")
set_property(CACHE SEAT_FUZZY_SPEC PROPERTY STRINGS ${SEAT_FUZZY_SPECS})
if(NOT SEAT_FUZZY_SPEC IN_LIST SEAT_FUZZY_SPECS)
  message(FATAL_ERROR "SEAT_FUZZY_SPEC=${SEAT_FUZZY_SPEC}: no firmware/config/${SEAT_FUZZY_SPEC}.fcl "
                      "(allowed: ${SEAT_FUZZY_SPECS})")
endif()
message(STATUS "fuzzy: firmware built from firmware/config/${SEAT_FUZZY_SPEC}.fcl (specs: ${SEAT_FUZZY_SPECS})")

foreach(_stem ${SEAT_FUZZY_SPECS})
  set(_tab ${CMAKE_CURRENT_SOURCE_DIR}/tables/${_stem})
  if(NOT EXISTS ${_tab}/fuzzy_tables.h OR NOT EXISTS ${_tab}/fuzzy_tables.c)
    message(FATAL_ERROR "firmware/config/${_stem}.fcl has no generated tables in ${_tab}: run tools/fuzzygen")
  endif()
  # fuzzy_core_<stem>: the fixed-point controller, C11, no float, builds for the host and arm-none-eabi.
  add_library(fuzzy_core_${_stem} STATIC fuzzy.c ${_tab}/fuzzy_tables.c)
  target_include_directories(fuzzy_core_${_stem} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} ${_tab})
  target_link_libraries(fuzzy_core_${_stem} PRIVATE seat_fw_flags)
  set_target_properties(fuzzy_core_${_stem} PROPERTIES C_STANDARD 11 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF)
  # The 1 kHz control path is optimised for speed even in the size-optimised firmware image (it is small).
  target_compile_options(fuzzy_core_${_stem} PRIVATE $<$<CONFIG:MinSizeRel>:-O2>)
  # "No floating point" enforced at build time on x86-64 hosts: any float/double use is a compile error.
  if(CMAKE_C_COMPILER_ID STREQUAL "GNU" AND CMAKE_SYSTEM_PROCESSOR MATCHES "^(x86_64|AMD64)$")
    target_compile_options(fuzzy_core_${_stem} PRIVATE -mgeneral-regs-only)
  endif()
  if(NOT CMAKE_CROSSCOMPILING)
    # fuzzy_ref_<stem>: double-precision exact reference with a runtime spec (host only); its default
    # spec is <stem>'s.
    add_library(fuzzy_ref_${_stem} STATIC fuzzy_ref.c)
    target_include_directories(fuzzy_ref_${_stem} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} PRIVATE ${_tab})
    target_link_libraries(fuzzy_ref_${_stem} PRIVATE seat_fw_flags PUBLIC m)
    set_target_properties(fuzzy_ref_${_stem} PROPERTIES C_STANDARD 11 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF
                                                        POSITION_INDEPENDENT_CODE ON)
  endif()
endforeach()

# The spec every firmware target links: fuzzy_core (and fuzzy_ref on the host).
add_library(fuzzy_core ALIAS fuzzy_core_${SEAT_FUZZY_SPEC})

if(NOT CMAKE_CROSSCOMPILING)
  add_library(fuzzy_ref ALIAS fuzzy_ref_${SEAT_FUZZY_SPEC})
  # seat_fuzzy_eval: the user-facing evaluation tool -> build/<preset>/bin/seat_fuzzy_eval
  add_executable(seat_fuzzy_eval ${PROJECT_SOURCE_DIR}/tools/seat_fuzzy_eval/seat_fuzzy_eval.c)
  target_link_libraries(seat_fuzzy_eval PRIVATE fuzzy_core fuzzy_ref seat_fw_flags m)
  set_target_properties(seat_fuzzy_eval PROPERTIES C_STANDARD 11 C_EXTENSIONS OFF)
  # strtok_r / POSIX in the host tool only
  target_compile_definitions(seat_fuzzy_eval PRIVATE _POSIX_C_SOURCE=200809L)
endif()
