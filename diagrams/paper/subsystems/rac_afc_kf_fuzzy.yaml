# yaml-language-server: $schema=../../../docs/diagram.schema.json
# RAC-AFC-KF with the fuzzy inertia estimator (Tables 1-2, eq 16): IN follows the KF's
# heading and feeds both RAC and AFC (the roundabout study, docs/roundabout.md).
extends: rac_afc_kf.yaml
name: rac-afc-kf-fuzzy-controller
parameters:
  fuzzy_params: {phi_unit: rad, phi_origin: 0.0}   # fuzzy_inertia's parameters
blocks:
  fuzzy: {type: fuzzy_inertia, params: $fuzzy_params}
  rac:   {type: rac, params: [$robot, $gains, {inertia_source: input}]}
  afc:   {type: afc, params: [$robot, {form: $afc_form, kt: $kt, inertia_source: input}]}
connections:
  - kf.pose[2] -> fuzzy.phi
  - fuzzy.inertia -> rac.inertia, afc.inertia
