# The otsv binary, run as a user would (exit codes, messages, files), and the report
# library behind `otsv report`.
otsv_add_test(cli_test
  SOURCES cli_test.cc
  DEPS nlohmann_json::nlohmann_json)
target_compile_definitions(cli_test PRIVATE OTSV_BINARY="$<TARGET_FILE:otsv>")
add_dependencies(cli_test otsv)

otsv_add_test(html_report_test
  SOURCES html_report_test.cc
  DEPS otsv::reports)
