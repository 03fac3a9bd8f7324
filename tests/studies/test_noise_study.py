from equiroad.studies.noise_study import ESTIMATORS, run_noise_study, summarise


def test_noise_study_small_grid():
    cases = run_noise_study(
        duration_s=12.0,
        classes=("C",),
        speeds=(20.0,),
        noise_levels=(0.0, 5.0),
        highpass_hz=(None, 0.3),
        estimators={"vrpc paper": ESTIMATORS["vrpc paper"]},
    )
    # clean + 2 noisy scenarios, 2 high-pass settings
    assert len(cases) == 6
    rows = {(r["noise_pct"], r["offset_drift"], r["highpass_hz"]): r for r in summarise(cases)}
    clean = rows[(0.0, False, None)]
    assert clean["mean_error_pct"] < 5 and clean["mean_correlation"] > 0.99
    # offset and drift without vrpc's own high-pass: metres of drift before every method
    # shared one conditioning (issue 13), 9 mm now (the road's content below 0.2 Hz)
    assert rows[(0.0, True, None)]["max_abs_error_m"] < 0.03
    assert rows[(0.0, True, 0.3)]["max_abs_error_m"] < 0.2
    # more noise, more in-band error
    assert rows[(5.0, True, 0.3)]["mean_error_pct"] > rows[(0.0, True, 0.3)]["mean_error_pct"]
