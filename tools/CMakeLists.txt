add_subdirectory(review)
add_subdirectory(design)
