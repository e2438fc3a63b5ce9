import gymnasium, empowernav

env = gymnasium.make("empowernav/CrowdNav-v0", humans=5, visible=True)   # humans see the robot
obs, info = env.reset(options={"case": 3})                                 # CrowdNav's test case 3
while True:
    obs, reward, terminated, truncated, info = env.step([0.0, 1.0])        # straight to the goal
    if terminated or truncated:
        break
print(info["outcome"], info["episode"]["time"], "s; empowerment per human:", info["empowerment"].round(2))
s, rows = empowernav.evaluate(lambda obs: [0.0, 1.0], episodes=100, visible=True)
print(f"success {s['success_rate']:.2f}, collision {s['collision_rate']:.2f}, Mean Empowerment {s['mean_empowerment']:.3f}")
