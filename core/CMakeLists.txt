# The library the robot runs: one static library per area, lowest first.
add_subdirectory(src/base)
add_subdirectory(src/geometry)
add_subdirectory(src/image)
add_subdirectory(src/klt)
add_subdirectory(src/io)
add_subdirectory(src/pathfollow)
add_subdirectory(src/person)
add_subdirectory(src/doors)
