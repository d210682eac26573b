# colav_link: the robot link's protocol (PROTOCOL.md), the robot side's safety rules and both ends'
# state, without sockets or Qt, so a robot's own software can link it. OpenSSL's libcrypto gives
# the HMAC tags, zlib the CRC-32.
find_package(OpenSSL REQUIRED)
find_package(ZLIB REQUIRED)
add_library(colav_link
  src/protocol.cpp
  src/endpoint.cpp
  src/robot_guard.cpp
  src/robot_link.cpp
  src/operator_link.cpp
)
add_library(colav::link ALIAS colav_link)
target_include_directories(colav_link PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                              $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
# Installed (packaging/) as colav::link for a robot's own project, which may build a shared
# library from it.
set_target_properties(colav_link PROPERTIES EXPORT_NAME link POSITION_INDEPENDENT_CODE ON)
target_link_libraries(colav_link PRIVATE OpenSSL::Crypto ZLIB::ZLIB $<BUILD_INTERFACE:colav_warnings>)
target_compile_features(colav_link PUBLIC cxx_std_20)
