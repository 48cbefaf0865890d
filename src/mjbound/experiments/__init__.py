"""The paper's experiments end to end: runs, videos, figures and the report."""
