# Build the book and run the tests on every push, with the README's two commands; publish
# the book to GitHub Pages from main (Settings > Pages > Source: GitHub Actions).
#
# The same as .ci/run: `make book` creates .venv (Python 3.11, the exact lock
# requirements/constraints.txt, the basilisk extra bsk==2.12.1), runs every notebook and
# builds _build/html with warnings as errors; `make test` runs the unit tests, every
# notebook under nbval and the browser tests on that build (the runner's Chrome).
name: book

on:
  push:
  pull_request:
  workflow_dispatch:

permissions:
  contents: read

concurrency:
  group: book-${{ github.ref }}
  cancel-in-progress: true

jobs:
  build:
    runs-on: ubuntu-latest
    timeout-minutes: 120
    steps:
      - uses: actions/checkout@v4

      - uses: actions/setup-python@v5
        with:
          python-version: "3.11"

      - name: Chromium for the browser tests
        run: |
          command -v chromium || command -v chromium-browser || command -v google-chrome || command -v google-chrome-stable

      - name: make book
        run: make book

      - name: Upload the book
        uses: actions/upload-artifact@v4
        with:
          name: book-html
          path: _build/html
          if-no-files-found: error

      - name: make test
        run: make test

      - name: Upload the browser screenshots
        if: always()
        uses: actions/upload-artifact@v4
        with:
          name: browser-screenshots
          path: _build/screenshots
          if-no-files-found: ignore

      - name: Upload the book for GitHub Pages
        if: github.event_name == 'push' && github.ref == 'refs/heads/main'
        uses: actions/upload-pages-artifact@v3
        with:
          path: _build/html

  deploy:
    if: github.event_name == 'push' && github.ref == 'refs/heads/main'
    needs: build
    runs-on: ubuntu-latest
    permissions:
      pages: write
      id-token: write
    environment:
      name: github-pages
      url: ${{ steps.deployment.outputs.page_url }}
    concurrency:
      group: pages
      cancel-in-progress: false
    steps:
      - name: Deploy to GitHub Pages
        id: deployment
        uses: actions/deploy-pages@v4
