add_subdirectory(process)
add_subdirectory(review)
add_subdirectory(design)
add_subdirectory(experiment)
