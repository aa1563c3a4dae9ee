# Host port: the SIL transports (seat_sil_bus, also linked by the plant's bus controller) and the ECU as a
# host process (seat_ecu_sil). LCM comes from the pinned PyPI wheel in .venv (REFERENCE.md §6).

# LCM (the .venv wheel) is found by firmware/protocol/CMakeLists.txt.
get_target_property(_lcm_gen lcm-gen LOCATION)

# --- the harness clock type (not part of the wire contract), generated at build time ---------------------
set(_gen ${CMAKE_CURRENT_BINARY_DIR}/lcmgen)
add_custom_command(
  OUTPUT ${_gen}/sil_step_t.c ${_gen}/sil_step_t.h
  COMMAND ${CMAKE_COMMAND} -E make_directory ${_gen}
  COMMAND ${_lcm_gen} -c --c-cpath ${_gen} --c-hpath ${_gen} ${CMAKE_CURRENT_SOURCE_DIR}/sil_step.lcm
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/sil_step.lcm
  COMMENT "lcm-gen sil_step.lcm (generated at build time)")

# --- transports: SocketCAN + LCM, fault injector --------------------------------------------------------
add_library(seat_sil_step_lcm STATIC ${_gen}/sil_step_t.c)
target_include_directories(seat_sil_step_lcm PUBLIC ${_gen})
target_link_libraries(seat_sil_step_lcm PUBLIC lcm)
add_library(seat_sil_bus STATIC sil_bus.c sil_bus_lcm.c sil_bus_lcm_map.c sil_fault.c sil_link.c sil_timer.c)
target_include_directories(seat_sil_bus PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(seat_sil_bus PUBLIC seat_protocol seat_lcm_c seat_sil_step_lcm lcm PRIVATE seat_fw_flags m)
# sil_link.c reads the app's named defaults (failsafe damping) from seat_ecu.h only; no link dependency.
target_include_directories(seat_sil_bus PRIVATE ${CMAKE_SOURCE_DIR}/firmware/app)
set_target_properties(seat_sil_bus seat_sil_step_lcm PROPERTIES POSITION_INDEPENDENT_CODE ON)

# --- the SIL's LCM recorder (lcm-logger without its 30-message queue limit; seat_sil_lcm_rec.c) -------------
add_executable(seat_sil_lcm_rec seat_sil_lcm_rec.c)
target_link_libraries(seat_sil_lcm_rec PRIVATE lcm seat_fw_flags)
set_target_properties(seat_sil_lcm_rec PROPERTIES BUILD_RPATH "$<TARGET_FILE_DIR:lcm>")

# --- the ECU as a host process ---------------------------------------------------------------------------
# The firmware fingerprint exchanged in HELLO (sil_fw_id.h): links the app it fingerprints.
add_library(seat_sil_fw_id STATIC sil_fw_id.c)
target_include_directories(seat_sil_fw_id PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(seat_sil_fw_id PUBLIC seat_ecu_app PRIVATE seat_fw_flags)
set_target_properties(seat_sil_fw_id PROPERTIES POSITION_INDEPENDENT_CODE ON)

# The production binary: no test hooks (sil_ecu_hooks_none.c). Its test build, seat_ecu_sil_test, is defined
# in tests/sil/CMakeLists.txt from the same seat_ecu_sil.c.
add_executable(seat_ecu_sil seat_ecu_sil.c sil_ecu_hooks_none.c)
target_link_libraries(seat_ecu_sil PRIVATE seat_ecu_app seat_sil_bus seat_sil_fw_id seat_fw_flags)
set_target_properties(seat_ecu_sil PROPERTIES BUILD_RPATH "$<TARGET_FILE_DIR:lcm>")

# The machine's own 1 kHz timer baseline beside a realtime run (the ECU's tick loop without its work).
add_executable(seat_timer_baseline seat_timer_baseline.c)
target_link_libraries(seat_timer_baseline PRIVATE seat_sil_bus seat_fw_flags)
set_target_properties(seat_timer_baseline PROPERTIES BUILD_RPATH "$<TARGET_FILE_DIR:lcm>")

# A minimal plant stand-in: checks the bus commands against an in-process instance (tests/sil, bench).
add_executable(seat_sil_probe seat_sil_probe.c)
target_link_libraries(seat_sil_probe PRIVATE seat_ecu_app seat_sil_bus seat_sil_fw_id seat_fw_flags m)
set_target_properties(seat_sil_probe PROPERTIES BUILD_RPATH "$<TARGET_FILE_DIR:lcm>")
