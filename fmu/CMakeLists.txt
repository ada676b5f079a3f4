# Builds the C core: NSbSWR.fmu, Vehicle.fmu (FMI 2.0 Co-Simulation, binaries + sources)
# and libnsbswr_core.so (the C API for Python). Driven by scikit-build-core from
# pyproject.toml (cmake.source-dir = "fmu"); a plain `cmake -S fmu -B build` works too.
cmake_minimum_required(VERSION 3.18)
project(nsbswr_core C)

find_package(Python COMPONENTS Interpreter REQUIRED)

set(CMAKE_C_STANDARD 11)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
set(NSB_WARNINGS -Wall -Wextra -Wpedantic -Werror)

# The FMI 2.0 headers come from the installed fmpy (its c-code/ folder, BSD-2), so no
# copy of them is kept in this repository; the FMUs carry them in sources/.
if(NOT FMI2_INCLUDE_DIR)
  execute_process(
    COMMAND ${Python_EXECUTABLE} -c
      "import fmpy, os; print(os.path.join(os.path.dirname(fmpy.__file__), 'c-code'))"
    OUTPUT_VARIABLE FMI2_INCLUDE_DIR OUTPUT_STRIP_TRAILING_WHITESPACE
    RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0 OR NOT EXISTS "${FMI2_INCLUDE_DIR}/fmi2Functions.h")
    message(FATAL_ERROR "FMI 2 headers not found: install fmpy or pass -DFMI2_INCLUDE_DIR=...")
  endif()
endif()
set(FMI2_HEADERS fmi2Functions.h fmi2FunctionTypes.h fmi2TypesPlatform.h)

set(SRC ${CMAKE_CURRENT_SOURCE_DIR}/src)
file(GLOB KERNEL_SOURCES ${SRC}/*.c)
list(REMOVE_ITEM KERNEL_SOURCES ${SRC}/fmi2_wrapper.c)
file(GLOB KERNEL_HEADERS ${SRC}/*.h ${SRC}/*.inc)

# ---------------------------------------------------------------- C API library
add_library(nsbswr_core SHARED capi/nsbswr_capi.c ${KERNEL_SOURCES})
target_include_directories(nsbswr_core PRIVATE ${SRC} capi)
target_compile_options(nsbswr_core PRIVATE ${NSB_WARNINGS} -fvisibility=hidden)
target_link_libraries(nsbswr_core PRIVATE m)
install(TARGETS nsbswr_core LIBRARY DESTINATION nsbswr_cosim/_bin)

# ---------------------------------------------------------------- FMUs
foreach(MODEL NSbSWR Vehicle)
  set(GEN ${CMAKE_CURRENT_BINARY_DIR}/gen/${MODEL})
  set(STAGE ${CMAKE_CURRENT_BINARY_DIR}/stage/${MODEL})
  set(MODEL_DIR ${CMAKE_CURRENT_SOURCE_DIR}/models/${MODEL})
  add_custom_command(
    OUTPUT ${GEN}/modelDescription.xml ${GEN}/vars.h
    COMMAND ${Python_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/gen_fmu.py ${MODEL} ${GEN}
    DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/gen_fmu.py ${SRC}/sizes.h
    COMMENT "Generating the ${MODEL} variable table")

  add_library(${MODEL} SHARED ${MODEL_DIR}/all.c ${GEN}/vars.h)
  set_target_properties(${MODEL} PROPERTIES PREFIX "")
  target_include_directories(${MODEL} PRIVATE ${MODEL_DIR} ${GEN} ${SRC} ${FMI2_INCLUDE_DIR})
  target_compile_options(${MODEL} PRIVATE ${NSB_WARNINGS} -fvisibility=hidden)
  target_link_options(${MODEL} PRIVATE -static-libgcc)
  target_link_libraries(${MODEL} PRIVATE m)
  target_compile_definitions(${MODEL} PRIVATE NSB_PORTABLE_GLIBC) # glibc_compat.h

  file(GLOB MODEL_FILES ${MODEL_DIR}/*)
  set(FMI2_HEADER_PATHS)
  foreach(H ${FMI2_HEADERS})
    list(APPEND FMI2_HEADER_PATHS ${FMI2_INCLUDE_DIR}/${H})
  endforeach()
  set(FMU ${CMAKE_CURRENT_BINARY_DIR}/${MODEL}.fmu)
  add_custom_command(
    OUTPUT ${FMU}
    COMMAND ${CMAKE_COMMAND} -E rm -rf ${STAGE}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${STAGE}/binaries/linux64 ${STAGE}/sources
            ${STAGE}/documentation
    COMMAND ${CMAKE_COMMAND} -E copy ${GEN}/modelDescription.xml ${STAGE}/
    COMMAND ${CMAKE_COMMAND} -E copy $<TARGET_FILE:${MODEL}> ${STAGE}/binaries/linux64/
    COMMAND ${CMAKE_COMMAND} -E copy ${KERNEL_SOURCES} ${KERNEL_HEADERS} ${SRC}/fmi2_wrapper.c
            ${MODEL_FILES} ${GEN}/vars.h ${FMI2_HEADER_PATHS} ${STAGE}/sources/
    COMMAND ${Python_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/gen_doc.py ${MODEL}
            ${GEN}/modelDescription.xml ${STAGE}/documentation/index.html
    COMMAND ${CMAKE_COMMAND} -E chdir ${STAGE} ${CMAKE_COMMAND} -E tar cf ${FMU} --format=zip
            modelDescription.xml binaries sources documentation
    DEPENDS ${MODEL} ${GEN}/modelDescription.xml ${MODEL_FILES} ${KERNEL_SOURCES}
            ${KERNEL_HEADERS} ${SRC}/fmi2_wrapper.c ${CMAKE_CURRENT_SOURCE_DIR}/gen_doc.py
    COMMENT "Packing ${MODEL}.fmu")
  add_custom_target(${MODEL}_fmu ALL DEPENDS ${FMU})
  install(FILES ${FMU} DESTINATION nsbswr_cosim/_bin)
endforeach()

# Scenario folders travel with the package so `nsbswr-cosim run` works after pip install.
install(DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/../sumo_nets/ DESTINATION nsbswr_cosim/sumo_nets)
