# sortboth_compile_shaders(TARGET <target> SOURCES <glsl files...> [INCLUDE_DIRS <dirs...>])
#
# Compiles GLSL to SPIR-V with glslangValidator at build time and embeds each result as
# a header `<file name>.spv.h` holding `const uint32_t <file name with '.' -> '_'>_spv[]`,
# written into the build tree and added to TARGET's private include path. A shader
# compile error fails the build. Installed with the package so host apps can use it.
find_program(SORTBOTH_GLSLANG_VALIDATOR glslangValidator REQUIRED)

function(sortboth_compile_shaders)
  cmake_parse_arguments(ARG "" "TARGET" "SOURCES;INCLUDE_DIRS" ${ARGN})
  if(NOT ARG_TARGET OR NOT ARG_SOURCES)
    message(FATAL_ERROR "sortboth_compile_shaders: TARGET and SOURCES are required")
  endif()
  set(out_dir "${CMAKE_CURRENT_BINARY_DIR}/${ARG_TARGET}_spirv")
  file(MAKE_DIRECTORY "${out_dir}")
  set(include_flags "")
  foreach(dir IN LISTS ARG_INCLUDE_DIRS)
    list(APPEND include_flags "-I${dir}")
  endforeach()
  set(headers "")
  foreach(src IN LISTS ARG_SOURCES)
    get_filename_component(src_abs "${src}" ABSOLUTE)
    get_filename_component(name "${src_abs}" NAME)
    string(REPLACE "." "_" var "${name}")
    set(header "${out_dir}/${name}.spv.h")
    add_custom_command(
      OUTPUT "${header}"
      COMMAND "${SORTBOTH_GLSLANG_VALIDATOR}" --target-env vulkan1.3 ${include_flags}
              --depfile "${header}.d" --vn "${var}_spv" -o "${header}" "${src_abs}"
      DEPENDS "${src_abs}"
      DEPFILE "${header}.d"
      COMMENT "glslang: ${name} -> SPIR-V"
      VERBATIM)
    list(APPEND headers "${header}")
  endforeach()
  target_sources(${ARG_TARGET} PRIVATE ${headers})
  target_include_directories(${ARG_TARGET} PRIVATE "${out_dir}")
endfunction()
