add_subdirectory(review)
