"""Reports: Table 4/5-style tables, stress tables, figures and rendered kitchen episodes."""
