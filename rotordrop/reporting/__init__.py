"""The HTML report: :mod:`~rotordrop.reporting.page` runs what is missing and renders the page
from ``templates/``; :mod:`~rotordrop.reporting.webviewer` copies the Rerun web viewer beside it.
"""
