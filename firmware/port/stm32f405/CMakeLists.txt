# STM32F405 seat-ECU image: seat_ecu.elf/.hex/.bin/.map (cortex-m4 preset, cmake/arm-none-eabi.cmake).

add_executable(seat_ecu startup.c main.c board.c can_bxcan.c)
target_include_directories(seat_ecu PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(seat_ecu PRIVATE seat_ecu_app seat_fw_flags)
set(_ld ${CMAKE_CURRENT_SOURCE_DIR}/stm32f405.ld)
target_link_options(seat_ecu PRIVATE -T${_ld} -Wl,-Map=$<TARGET_FILE_DIR:seat_ecu>/seat_ecu.map -Wl,--cref)
set_target_properties(seat_ecu PROPERTIES LINK_DEPENDS ${_ld})
add_custom_command(TARGET seat_ecu POST_BUILD
  COMMAND ${CMAKE_OBJCOPY} -O ihex $<TARGET_FILE:seat_ecu> $<TARGET_FILE_DIR:seat_ecu>/seat_ecu.hex
  COMMAND ${CMAKE_OBJCOPY} -O binary $<TARGET_FILE:seat_ecu> $<TARGET_FILE_DIR:seat_ecu>/seat_ecu.bin
  COMMAND ${CMAKE_SIZE} -A -x $<TARGET_FILE:seat_ecu>
  COMMENT "seat_ecu: .hex, .bin, .map")
