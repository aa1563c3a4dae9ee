# Emulator images for qemu-system-arm -M mps2-an386 (Cortex-M4), built by the cortex-m4 preset.
# The host ctests in tests/target run them (see tests/target/README.md):
#   seat_emu_fuzzy.elf  test image 1: fuzzy_core over a host-generated vector file (the SEAT_FUZZY_SPEC spec)
#   seat_emu_fuzzy_<stem>.elf  the same for each checked-in spec firmware/config/<stem>.fcl
#   seat_emu_app.elf    test image 2: seat_ecu_app through a scripted frame sequence
#   seat_emu_hang.elf   never ends, or faults with arg `fault` (the runner's timeout/fault tests)
#   seat_emu_bench.elf  tools/bench target: instruction counts (icount + SysTick, see icount.c)
add_library(seat_emu_rt STATIC startup.c semihost.c icount.c)
target_include_directories(seat_emu_rt PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(seat_emu_rt PRIVATE seat_fw_flags)

set(_ld ${CMAKE_CURRENT_SOURCE_DIR}/mps2_an386.ld)
function(seat_emu_image name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE seat_emu_rt seat_fw_flags)
  # startup.c must be linked whole (vector table, Reset_Handler): it is referenced via ENTRY only.
  target_link_options(${name} PRIVATE -T${_ld} -Wl,--undefined=Reset_Handler
    -Wl,-Map=$<TARGET_FILE_DIR:${name}>/${name}.map)
  set_target_properties(${name} PROPERTIES LINK_DEPENDS ${_ld})
endfunction()

seat_emu_image(seat_emu_hang emu_hang_main.c)

seat_emu_image(seat_emu_fuzzy emu_fuzzy_main.c)
target_link_libraries(seat_emu_fuzzy PRIVATE fuzzy_core)
foreach(_stem ${SEAT_FUZZY_SPECS})
  seat_emu_image(seat_emu_fuzzy_${_stem} emu_fuzzy_main.c)
  target_link_libraries(seat_emu_fuzzy_${_stem} PRIVATE fuzzy_core_${_stem})
endforeach()

seat_emu_image(seat_emu_app emu_app_main.c app_script.c)
target_link_libraries(seat_emu_app PRIVATE seat_ecu_app)

seat_emu_image(seat_emu_bench emu_bench_main.c ${CMAKE_CURRENT_SOURCE_DIR}/../stm32f405/can_bxcan.c)
# The MCU's CAN driver is measured too, against RAM stand-ins for its registers.
target_include_directories(seat_emu_bench PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../stm32f405)
target_compile_definitions(seat_emu_bench PRIVATE STM32_REGS_FAKE=1)
target_sources(seat_emu_bench PRIVATE app_script.c)
target_link_libraries(seat_emu_bench PRIVATE seat_ecu_app)
target_link_libraries(seat_emu_bench PRIVATE fuzzy_core)
