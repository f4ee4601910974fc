find_package(EXPAT REQUIRED)
# The report library: renderers, the run summary every study gets, the helpers the kinds share.
beamride_add_test(test_reports SOURCES test_reports.cpp LIBS beamride_reports beamride_db LABELS unit)
# The figures of a kind's sections (a single-pulse sweep written through db::Writer) and the figure
# files' names and data.
beamride_add_test(test_report_figures SOURCES test_report_figures.cpp
  LIBS beamride_reports beamride_studies beamride_test_support beamride_db LABELS unit)
# `beamride report` through build/beamride.
beamride_add_test(test_report_cli SOURCES test_report_cli.cpp
  LIBS beamride_test_support beamride_db SQLite::SQLite3 EXPAT::EXPAT LABELS integration
  SLOW ReportCli.HtmlReportRendersInHeadlessChromium ReportCli.WideTablesScrollInTheirBoxAndEveryFigureNamesItsStudy
  ReportCli.PulseSweepReportRendersInHeadlessChromium ReportCli.FiguresAsFilesSvgPngAndCsvPerFigure
  ReportCli.FiguresWithoutRsvgConvertAreSvgOnlyAndSaySo ReportCli.UncertaintyReportRendersInHeadlessChromiumAndAsFiles
  ReportCli.AeroReportQuotesAConvergenceStudysGridUncertainty)
add_dependencies(test_report_cli beamride)
