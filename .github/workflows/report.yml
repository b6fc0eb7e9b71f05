# Build the verification and the HTML report with `nox -s verify`, the documentation under it
# with `nox -s docs` (reports/site/docs), and publish reports/site as the project's pages.
name: report
on:
  push:
    branches: [main]
  workflow_dispatch:
permissions:
  contents: read
  pages: write
  id-token: write
jobs:
  report:
    runs-on: ubuntu-latest
    timeout-minutes: 90
    steps:
      - uses: actions/checkout@v4
      - uses: actions/setup-python@v5
        with:
          python-version: "3.11"
      # Playwright's own Chromium, for the report's and the viewer's checks (the sessions use a
      # system Chromium when there is one)
      - run: python -m pip install nox playwright && python -m playwright install --with-deps chromium
      - run: nox -s tests
      - run: nox -s verify
      - run: nox -s docs
      - uses: actions/upload-pages-artifact@v3
        with:
          path: reports/site
  deploy:
    needs: report
    runs-on: ubuntu-latest
    environment:
      name: github-pages
    steps:
      - uses: actions/deploy-pages@v4
