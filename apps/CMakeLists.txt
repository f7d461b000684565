add_subdirectory(anemone)
