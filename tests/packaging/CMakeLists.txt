# The package and what it ships (packaging/).
set(app_id io.github.colav.Studio)
add_test(NAME packaging.desktop_entry
         COMMAND desktop-file-validate ${PROJECT_SOURCE_DIR}/packaging/${app_id}.desktop)
# Warnings fail it too (appstreamcli's exit status); infos and pedantic notes do not.
add_test(NAME packaging.appstream
         COMMAND appstreamcli validate --no-net ${PROJECT_SOURCE_DIR}/packaging/${app_id}.metainfo.xml)
add_test(NAME packaging.release_notes
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/check_release.sh ${PROJECT_SOURCE_DIR} ${PROJECT_VERSION})
# Builds the .deb from this build tree, installs it, runs what is installed, removes it. It needs
# every program built, so it is only there when they all are.
if(TARGET colav-studio AND TARGET colav-sim AND TARGET colav-robot AND TARGET colav-bench)
  add_test(NAME packaging.deb
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/package_test.sh ${CMAKE_BINARY_DIR} ${PROJECT_SOURCE_DIR})
  # It installs into /usr: nothing else that could see the installed files runs beside it.
  set_tests_properties(packaging.deb PROPERTIES SKIP_RETURN_CODE 77 RUN_SERIAL TRUE TIMEOUT 900)
endif()
