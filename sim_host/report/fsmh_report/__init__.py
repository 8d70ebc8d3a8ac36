"""fsmh-report: PNG figures and markdown reports from fsmh-sim sweep directories.

The package behind the `fsmh-report` command (sim_host/report/fsmh-report): `cli` parses the command
line and publishes atomically, `inputs` loads and validates a sweep directory, `scenarios` describes
the models, the three UN R157 scenario families and fsmh's occupied cut-in, `plotting` holds the
drawing helpers, one `fig_*` module per figure, `sweep_report` and `markdown` write one sweep's
report.md (`report_cut_in`, `report_scenario`, `report_occupied` per scenario), `combined` the report
over several sweeps.

Host tool: Debian's python3-matplotlib, python3-numpy and python3-scipy through /usr/bin/python3.
"""
