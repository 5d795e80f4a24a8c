# Social-GAN's evaluation (agrimgupta92/sgan, as its loader and evaluate_model do it).
name: sgan
split: leave_one_out      # test = the held-out scene's all_data file(s)
obs_s: 3.2                # 8 observed steps ...
pred_s: 4.8               # ... 12 predicted
dt_s: 0.4                 # nominal step (biwi_eth is really 0.667 s; the published tables use 0.4)
k: 20
min_over: window          # best of K by the summed error of each window (scene-sequence)
min_history_s: 3.2        # a full observation
partial_tracks: false     # only agents present in all 20 steps
min_agents: 2             # windows with more than one fully tracked agent
frame: world              # absolute world coordinates (metres)
cv_lag: 1                 # constant velocity from the last two positions
