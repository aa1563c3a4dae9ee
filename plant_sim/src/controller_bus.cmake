# Extra links of the bus controllers (owner: SIL engineer), included by plant_sim/CMakeLists.txt.
if(TARGET seat_sil_bus)
  target_link_libraries(plant_core PUBLIC seat_sil_bus)
  target_compile_definitions(plant_core PUBLIC PLANT_HAVE_SIL_BUS)
endif()
