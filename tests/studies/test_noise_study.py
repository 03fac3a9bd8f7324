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


def test_the_varying_speed_drive():
    """5 -> 30 m/s, braking to a stop and standing, class C: noise-free the inverse's
    profile over distance is within 0.44 % (measured) of the truth's in 0.05-2 cycles/m;
    with 2 % noise (of the whole record's RMS) 1.8 %. It read 16.7 % while the profile's
    end past the last moving sample was extrapolated (a cubic through the noisy slow
    samples; now held flat): the slow sections carry little acceleration (a = w^2 h) and
    the same noise."""
    from equiroad.studies.noise_study import VARYING

    cases = run_noise_study(duration_s=30.0, classes=("C",), speeds=(VARYING,),
                            noise_levels=(2.0,), highpass_hz=(None,),
                            estimators={"inverse": ESTIMATORS["inverse"]})  # fmt: skip
    by = {(c.noise_pct, c.offset_drift): c for c in cases}
    clean, noisy = by[(0.0, False)], by[(2.0, True)]
    assert clean.speed_profile == VARYING and 10.0 < clean.speed_m_s < 20.0
    assert clean.profile_error_pct < 1.0 and clean.error_pct < 0.5
    assert clean.profile_error_pct < noisy.profile_error_pct < 3.0
    (row,) = [r for r in summarise(cases) if r["noise_pct"] == 0.0 and not r["offset_drift"]]
    assert row["speed_profile"] == VARYING and row["mean_profile_error_pct"] < 1.0
