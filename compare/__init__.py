"""Runs both solvers on the same cases and reports how far they agree (Table 1 and more)."""
