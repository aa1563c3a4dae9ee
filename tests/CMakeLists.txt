# GoogleTest suites, one folder per module (tests/<module>/); Python tests (pytest) live beside them.
foreach(sub fuzzy protocol app fuzz plant target sil experiment)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${sub}/CMakeLists.txt)
    add_subdirectory(${sub})
  endif()
endforeach()
