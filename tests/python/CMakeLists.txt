# The Python of studies and figures (study/, scripts/) under Debian's python3, which
# scripts/setup gives numpy, scipy, matplotlib and tomli-w.
add_test(NAME python_study_and_figure_scripts
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_scripts.py)
set_tests_properties(python_study_and_figure_scripts PROPERTIES TIMEOUT 60)
