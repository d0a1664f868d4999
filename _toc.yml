# Table of contents (Jupyter Book 1). The scenario chapters are the notebooks that
# `make results` executes into book/generated/, in the order of
# dyncompare.scenarios.registry.SCENARIOS (tests/test_cli.py checks that the two agree).
format: jb-book
root: book/intro
chapters:
  - file: book/generated/scenarioCompareOrbit
  - file: book/generated/scenarioCompareTorque
  - file: book/generated/scenarioCompareRwPanels
  - file: book/generated/scenarioCompareFlexPanels
  - file: book/generated/scenarioCompareOrbitMultibody
  - file: book/generated/scenarioCompareVariableMass
  - file: book/generated/validationBasilisk
  - file: book/generated/sweepOrbitDt
  - file: book/generated/benchmarkScaling
  - file: book/generated/scenarioCompareParetoRwPanels
  - file: book/generated/scenarioCompareParetoFlexPanels
  - file: book/overview
  - file: book/conventions
  - file: book/equations
  - file: book/reproducing
  - file: book/compare_your_own
  - file: book/api
  - file: book/bibliography
