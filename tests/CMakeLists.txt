find_package(GTest REQUIRED)
include(GoogleTest)

# One test executable per layer; each folder mirrors the library it tests.
add_subdirectory(statistics)
add_subdirectory(sim)
add_subdirectory(synthesis)
add_subdirectory(study)
add_subdirectory(reports)
# The installed package, used from a separate project (find_package(hinfmc)).
add_subdirectory(package)
