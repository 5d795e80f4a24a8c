# The Social-Ways code's evaluation (test(n_gen_samples=20), predict_cv).
name: socialways
split: leave_one_out      # the code's own split is temporal within a scene (prediction.split=temporal)
obs_s: 3.2
pred_s: 4.8
dt_s: 0.4
k: 20
min_over: agent           # best of K per pedestrian, min ADE and min FDE taken independently
min_history_s: 3.2
partial_tracks: false
min_agents: 1             # lone pedestrians count
frame: world
cv_lag: 2                 # predict_cv: velocity = (p[-1] - p[-3]) / 2
