# The firmware images for the KL-1 board, cross-compiled with
# cmake/arm-none-eabi.toolchain.cmake (driven by the top-level build as an
# ExternalProject; see cmake/KinelogFirmware.cmake).
cmake_minimum_required(VERSION 3.25)
project(kinelog-firmware C CXX ASM)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT KINELOG_ROOT)
    get_filename_component(KINELOG_ROOT ${CMAKE_CURRENT_SOURCE_DIR}/.. ABSOLUTE)
endif()

add_subdirectory(${KINELOG_ROOT}/common common)
add_subdirectory(${KINELOG_ROOT}/firmware/app app)
