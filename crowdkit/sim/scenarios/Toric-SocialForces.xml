<?xml version="1.0" encoding="utf-8"?>
<Simulation delta_time="0.1" end_time="30">
	<World type="Toric" width="10" height="10" />
	<Policies file="policies/SocialForces.xml" />
	<Agents file="agents/Toric20.xml" />
</Simulation>
