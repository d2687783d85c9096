"""Reports: tables, HTML, plots and explored-graph pictures, made from result and trace files only."""
