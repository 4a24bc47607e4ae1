#!/usr/bin/env bash
# cosmo reproduces the shared reference numbers (astropy 5.2.1 distances, colossus c(M),
# PyAutoLens NFW parameters) for both cosmologies at z_l = 0.2, z_s = 2.5.
set -euo pipefail
reference="${SUBLENS_SHARED:-$SUBLENS_ROOT/../shared}/reference/cosmology-nfw.json"
[[ -r "$reference" ]] || { echo "FAIL: no shared reference at $reference (the clone must sit beside shared/)" >&2; exit 1; }
python="${PYTHON:-/usr/bin/python3}"
"$SUBLENS_BIN/cosmo" --zl 0.2 --zs 2.5 --m200 5e8 --m200 5e9 -o planck15.json
"$SUBLENS_BIN/cosmo" --zl 0.2 --zs 2.5 --cosmology flat-67.7-0.307 --m200 5e8 --m200 5e9 -o flat.json
"$python" - "$reference" planck15.json flat.json <<'PY'
import json, sys
ref = json.load(open(sys.argv[1]))
cases = [(sys.argv[2], "astropy_Planck15", "astropy_Planck15"),
         (sys.argv[3], "flat_67.7_0.307_noRad", "flat_H67.7_Om0.307_noRad")]
worst = {}
def check(name, got, want, rtol):
    rel = abs(got / want - 1.0)
    worst[name] = max(worst.get(name, 0.0), rel)
    assert rel <= rtol, f"{name}: {got} vs {want} (rel {rel:.2e} > {rtol})"
for path, lensing_key, nfw_key in cases:
    out = json.load(open(path))
    lens = ref["astropy_lensing_zl0.2_zs2.5"][lensing_key]
    for key, ref_key in [("D_d_Mpc", "D_d_Mpc"), ("D_s_Mpc", "D_s_Mpc"), ("D_ds_Mpc", "D_ds_Mpc"),
                         ("kpc_per_arcsec", "kpc_per_arcsec_zl"),
                         ("sigma_crit_Msun_per_kpc2", "Sigma_crit_Msun_per_kpc2"),
                         ("sigma_crit_Msun_per_arcsec2", "Sigma_crit_Msun_per_arcsec2"),
                         ("rho_crit_Msun_per_kpc3", "rho_crit_z0p2_Msun_per_kpc3")]:
        check(key, out[key], lens[ref_key], 1e-8)
    wanted = ref["subhalo_NFW_pyautolens_convention_zl0.2_zs2.5"]["models"][nfw_key]
    assert len(out["nfw"]) == len(wanted) == 2, (len(out["nfw"]), len(wanted))  # zip would stop short
    for halo, want in zip(out["nfw"], wanted):
        assert halo["m200_Msun"] == want["m200_Msun"]
        check("r200_kpc", halo["r200_kpc"], want["r200_kpc"], 1e-9)
        for key, ref_key in [("c200", "c200c"), ("rs_kpc", "rs_kpc"), ("rs_arcsec", "rs_arcsec"),
                             ("kappa_s", "kappa_s")]:
            check(key, halo[key], want[ref_key], 1e-3)
print("worst relative differences:", json.dumps({k: float(f"{v:.2e}") for k, v in worst.items()}))
PY
