# The seat ECU application: platform-free C11 (host SIL, the plant's in-process mode, Cortex-M4).
add_library(seat_ecu_app STATIC seat_ecu.c)
target_include_directories(seat_ecu_app PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(seat_ecu_app PUBLIC seat_protocol fuzzy_core PRIVATE seat_fw_flags)
