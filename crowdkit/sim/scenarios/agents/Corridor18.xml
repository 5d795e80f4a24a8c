<?xml version="1.0" encoding="utf-8"?>
<Agents>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6">
		<pos x="-12.0000" y="-1.0000" />
		<goal x="18.0000" y="-1.0000" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6">
		<pos x="-10.5000" y="0.0000" />
		<goal x="18.0000" y="0.0000" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6">
		<pos x="-9.0000" y="1.0000" />
		<goal x="18.0000" y="1.0000" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6">
		<pos x="-7.5000" y="-1.0000" />
		<goal x="18.0000" y="-1.0000" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6">
		<pos x="-6.0000" y="0.0000" />
		<goal x="18.0000" y="0.0000" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6">
		<pos x="-4.5000" y="1.0000" />
		<goal x="18.0000" y="1.0000" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6">
		<pos x="-3.0000" y="-1.0000" />
		<goal x="18.0000" y="-1.0000" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6">
		<pos x="-1.5000" y="0.0000" />
		<goal x="18.0000" y="0.0000" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6">
		<pos x="0.0000" y="1.0000" />
		<goal x="18.0000" y="1.0000" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6">
		<pos x="12.0000" y="0.0000" />
		<goal x="-18.0000" y="0.0000" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6">
		<pos x="10.5000" y="1.0000" />
		<goal x="-18.0000" y="1.0000" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6">
		<pos x="9.0000" y="-1.0000" />
		<goal x="-18.0000" y="-1.0000" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6">
		<pos x="7.5000" y="0.0000" />
		<goal x="-18.0000" y="0.0000" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6">
		<pos x="6.0000" y="1.0000" />
		<goal x="-18.0000" y="1.0000" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6">
		<pos x="4.5000" y="-1.0000" />
		<goal x="-18.0000" y="-1.0000" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6">
		<pos x="3.0000" y="0.0000" />
		<goal x="-18.0000" y="0.0000" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6">
		<pos x="1.5000" y="1.0000" />
		<goal x="-18.0000" y="1.0000" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6">
		<pos x="0.0000" y="-1.0000" />
		<goal x="-18.0000" y="-1.0000" />
		<Policy id="0" />
	</Agent>
</Agents>
