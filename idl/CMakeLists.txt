# Generates the C++ wire types from maglev.idl with fastddsgen at build time.
# Nothing generated is committed; it lands in the build tree.
find_program(FASTDDSGEN fastddsgen REQUIRED)
set(MAGLEV_IDL ${CMAKE_CURRENT_SOURCE_DIR}/maglev.idl)
set(GEN_DIR ${CMAKE_CURRENT_BINARY_DIR}/generated)
set(GEN_SOURCES ${GEN_DIR}/maglev.cxx ${GEN_DIR}/maglevPubSubTypes.cxx)
set(GEN_HEADERS ${GEN_DIR}/maglev.h ${GEN_DIR}/maglevPubSubTypes.h)
add_custom_command(
  OUTPUT ${GEN_SOURCES} ${GEN_HEADERS}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${GEN_DIR}
  COMMAND ${FASTDDSGEN} -replace -d ${GEN_DIR} ${MAGLEV_IDL} > ${GEN_DIR}/fastddsgen.log
  DEPENDS ${MAGLEV_IDL}
  COMMENT "fastddsgen maglev.idl"
  VERBATIM)
add_library(maglev_idl STATIC ${GEN_SOURCES})
target_include_directories(maglev_idl SYSTEM PUBLIC ${GEN_DIR})
target_link_libraries(maglev_idl PUBLIC fastcdr fastrtps)
set_target_properties(maglev_idl PROPERTIES POSITION_INDEPENDENT_CODE ON)



# The IDL text compiled into the binaries (the recorder writes it as the omgidl
# schema of every channel), regenerated whenever maglev.idl changes.
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${MAGLEV_IDL})
file(READ ${MAGLEV_IDL} MAGLEV_IDL_TEXT)
configure_file(idl_text.cpp.in ${GEN_DIR}/idl_text.cpp @ONLY)
target_sources(maglev_idl PRIVATE ${GEN_DIR}/idl_text.cpp)
