<?xml version="1.0" encoding="utf-8"?>
<Simulation delta_time="0.1" end_time="40">
	<World type="Infinite">
		<Obstacles file="obstacles/Corridor.xml" />
	</World>
	<Policies file="policies/PLEdestrians.xml" />
	<Agents file="agents/Corridor18.xml" />
</Simulation>
