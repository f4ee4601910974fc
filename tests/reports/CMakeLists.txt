# The report library: renderers, the run summary every study gets, the helpers the kinds share.
beamride_add_test(test_reports SOURCES test_reports.cpp LIBS beamride_reports beamride_db LABELS unit)
# `beamride report` through build/beamride.
beamride_add_test(test_report_cli SOURCES test_report_cli.cpp
  LIBS beamride_test_support beamride_db SQLite::SQLite3 LABELS integration
  SLOW ReportCli.HtmlReportRendersInHeadlessChromium ReportCli.WideTablesScrollInTheirBoxAndEveryFigureNamesItsStudy)
add_dependencies(test_report_cli beamride)
