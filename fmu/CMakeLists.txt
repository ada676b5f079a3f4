# Builds the C core: NSbSWR.fmu, Vehicle.fmu (FMI 2.0 Co-Simulation, binaries + sources),
# NSbSWR-fmi3.fmu, Vehicle-fmi3.fmu (the same as FMI 3.0)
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

# The FMI 2.0 and 3.0 headers come from the installed fmpy (its c-code/ folder, BSD-2), so no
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

# src/ is one folder a layer, bottom up; each includes only the layers below it
# (tests/test_layers.py): base (sizes, plain types) <- numerics (intervals, AD, zonotopes,
# geometry) <- law (the control law, the plant, target assignment, the limit cycle) <-
# monitor (reachability) <- policy (risk, Algorithm 3, the fail-safe) <- fmi (the wrappers);
# models/ and capi/ sit on top. Headers are included by name, so an FMU's sources/ is flat.
set(SRC ${CMAKE_CURRENT_SOURCE_DIR}/src)
set(LAYERS base numerics law monitor policy fmi)
set(LAYER_DIRS)
foreach(L ${LAYERS})
  list(APPEND LAYER_DIRS ${SRC}/${L})
endforeach()
file(GLOB KERNEL_SOURCES ${SRC}/base/*.c ${SRC}/numerics/*.c ${SRC}/law/*.c ${SRC}/monitor/*.c
     ${SRC}/policy/*.c)
file(GLOB KERNEL_HEADERS ${SRC}/*/*.h ${SRC}/*/*.inc)

# ---------------------------------------------------------------- C API library
file(GLOB CAPI_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/capi/*.c) # by what each exposes
add_library(nsbswr_core SHARED ${CAPI_SOURCES} ${KERNEL_SOURCES})
target_include_directories(nsbswr_core PRIVATE ${LAYER_DIRS} capi)
target_compile_options(nsbswr_core PRIVATE ${NSB_WARNINGS} -fvisibility=hidden)
target_link_libraries(nsbswr_core PRIVATE m)
install(TARGETS nsbswr_core LIBRARY DESTINATION nsbswr_cosim/_bin)

# ---------------------------------------------------------------- FMUs
# Each model twice from the same sources: <MODEL>.fmu (FMI 2.0) and <MODEL>-fmi3.fmu
# (FMI 3.0: slot groups as arrays). gen_fmu.py writes each version's variable table; all.c
# picks the wrapper by the NSB_FMI_VERSION it defines.
foreach(FMI 2 3)
  if(FMI EQUAL 2)
    set(SUFFIX "")
    set(PLATFORM linux64)
    set(WRAPPER ${SRC}/fmi/fmi2_wrapper.c)
    set(FMI_HEADERS fmi2Functions.h fmi2FunctionTypes.h fmi2TypesPlatform.h)
  else()
    set(SUFFIX "-fmi3")
    set(PLATFORM x86_64-linux)
    set(WRAPPER ${SRC}/fmi/fmi3_wrapper.c)
    set(FMI_HEADERS fmi3Functions.h fmi3FunctionTypes.h fmi3PlatformTypes.h)
  endif()
  set(FMI_HEADER_PATHS)
  foreach(H ${FMI_HEADERS})
    list(APPEND FMI_HEADER_PATHS ${FMI2_INCLUDE_DIR}/${H})
  endforeach()
  foreach(MODEL NSbSWR Vehicle)
    set(TARGET ${MODEL}${SUFFIX})
    set(GEN ${CMAKE_CURRENT_BINARY_DIR}/gen${FMI}/${MODEL})
    set(STAGE ${CMAKE_CURRENT_BINARY_DIR}/stage${FMI}/${MODEL})
    set(MODEL_DIR ${CMAKE_CURRENT_SOURCE_DIR}/models/${MODEL})
    set(GEN_OUT ${GEN}/modelDescription.xml ${GEN}/vars.h)
    set(EXTRA_SOURCES)
    if(FMI EQUAL 3)
      list(APPEND GEN_OUT ${GEN}/buildDescription.xml)
      set(EXTRA_SOURCES ${GEN}/buildDescription.xml)
    endif()
    add_custom_command(
      OUTPUT ${GEN_OUT}
      COMMAND ${Python_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/gen_fmu.py ${MODEL} ${GEN} ${FMI}
      DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/gen_fmu.py ${CMAKE_CURRENT_SOURCE_DIR}/fmu_tables.py
              ${SRC}/base/sizes.h
      COMMENT "Generating the ${MODEL} variable table (FMI ${FMI})")

    add_library(${TARGET} SHARED ${MODEL_DIR}/all.c ${GEN}/vars.h)
    set_target_properties(${TARGET} PROPERTIES PREFIX "" OUTPUT_NAME ${MODEL}
                          LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/lib${FMI})
    target_include_directories(${TARGET} PRIVATE ${MODEL_DIR} ${GEN} ${LAYER_DIRS} ${FMI2_INCLUDE_DIR})
    target_compile_options(${TARGET} PRIVATE ${NSB_WARNINGS} -fvisibility=hidden)
    target_link_options(${TARGET} PRIVATE -static-libgcc)
    target_link_libraries(${TARGET} PRIVATE m)
    target_compile_definitions(${TARGET} PRIVATE NSB_PORTABLE_GLIBC) # glibc_compat.h

    file(GLOB MODEL_FILES ${MODEL_DIR}/*)
    set(FMU ${CMAKE_CURRENT_BINARY_DIR}/${TARGET}.fmu)
    add_custom_command(
      OUTPUT ${FMU}
      COMMAND ${CMAKE_COMMAND} -E rm -rf ${STAGE}
      COMMAND ${CMAKE_COMMAND} -E make_directory ${STAGE}/binaries/${PLATFORM} ${STAGE}/sources
              ${STAGE}/documentation
      COMMAND ${CMAKE_COMMAND} -E copy ${GEN}/modelDescription.xml ${STAGE}/
      COMMAND ${CMAKE_COMMAND} -E copy $<TARGET_FILE:${TARGET}> ${STAGE}/binaries/${PLATFORM}/
      COMMAND ${CMAKE_COMMAND} -E copy ${KERNEL_SOURCES} ${KERNEL_HEADERS} ${WRAPPER}
              ${MODEL_FILES} ${GEN}/vars.h ${FMI_HEADER_PATHS} ${EXTRA_SOURCES} ${STAGE}/sources/
      COMMAND ${Python_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/gen_doc.py ${MODEL}
              ${GEN}/modelDescription.xml ${STAGE}/documentation/index.html
      COMMAND ${CMAKE_COMMAND} -E chdir ${STAGE} ${CMAKE_COMMAND} -E tar cf ${FMU} --format=zip
              modelDescription.xml binaries sources documentation
      DEPENDS ${TARGET} ${GEN_OUT} ${MODEL_FILES} ${KERNEL_SOURCES} ${KERNEL_HEADERS} ${WRAPPER}
              ${CMAKE_CURRENT_SOURCE_DIR}/gen_doc.py
      COMMENT "Packing ${TARGET}.fmu")
    add_custom_target(${TARGET}_fmu ALL DEPENDS ${FMU})
    install(FILES ${FMU} DESTINATION nsbswr_cosim/_bin)
  endforeach()
endforeach()

# Scenario folders travel with the package so `nsbswr-cosim run` works after pip install.
install(DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/../sumo_nets/ DESTINATION nsbswr_cosim/sumo_nets)
