extends: _rac_afc_measured.yaml
name: rac-afc-measured-none
