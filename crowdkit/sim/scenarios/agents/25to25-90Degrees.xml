<?xml version="1.0" encoding="utf-8"?>
<Agents>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6">
		<pos x="-12.0000" y="-2.0000" />
		<goal x="18.0000" y="-2.0000" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6">
		<pos x="-11.0000" y="-2.0000" />
		<goal x="19.0000" y="-2.0000" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6">
		<pos x="-10.0000" y="-2.0000" />
		<goal x="20.0000" y="-2.0000" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6">
		<pos x="-9.0000" y="-2.0000" />
		<goal x="21.0000" y="-2.0000" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6">
		<pos x="-8.0000" y="-2.0000" />
		<goal x="22.0000" y="-2.0000" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6">
		<pos x="-12.0000" y="-1.0000" />
		<goal x="18.0000" y="-1.0000" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6">
		<pos x="-11.0000" y="-1.0000" />
		<goal x="19.0000" y="-1.0000" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6">
		<pos x="-10.0000" y="-1.0000" />
		<goal x="20.0000" y="-1.0000" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6">
		<pos x="-9.0000" y="-1.0000" />
		<goal x="21.0000" y="-1.0000" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6">
		<pos x="-8.0000" y="-1.0000" />
		<goal x="22.0000" y="-1.0000" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6">
		<pos x="-12.0000" y="0.0000" />
		<goal x="18.0000" y="0.0000" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6">
		<pos x="-11.0000" y="0.0000" />
		<goal x="19.0000" y="0.0000" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6">
		<pos x="-10.0000" y="0.0000" />
		<goal x="20.0000" y="0.0000" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6">
		<pos x="-9.0000" y="0.0000" />
		<goal x="21.0000" y="0.0000" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6">
		<pos x="-8.0000" y="0.0000" />
		<goal x="22.0000" y="0.0000" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6">
		<pos x="-12.0000" y="1.0000" />
		<goal x="18.0000" y="1.0000" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6">
		<pos x="-11.0000" y="1.0000" />
		<goal x="19.0000" y="1.0000" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6">
		<pos x="-10.0000" y="1.0000" />
		<goal x="20.0000" y="1.0000" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6">
		<pos x="-9.0000" y="1.0000" />
		<goal x="21.0000" y="1.0000" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6">
		<pos x="-8.0000" y="1.0000" />
		<goal x="22.0000" y="1.0000" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6">
		<pos x="-12.0000" y="2.0000" />
		<goal x="18.0000" y="2.0000" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6">
		<pos x="-11.0000" y="2.0000" />
		<goal x="19.0000" y="2.0000" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6">
		<pos x="-10.0000" y="2.0000" />
		<goal x="20.0000" y="2.0000" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6">
		<pos x="-9.0000" y="2.0000" />
		<goal x="21.0000" y="2.0000" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6">
		<pos x="-8.0000" y="2.0000" />
		<goal x="22.0000" y="2.0000" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6">
		<pos x="-2.0000" y="-12.0000" />
		<goal x="-2.0000" y="18.0000" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6">
		<pos x="-1.0000" y="-12.0000" />
		<goal x="-1.0000" y="18.0000" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6">
		<pos x="0.0000" y="-12.0000" />
		<goal x="0.0000" y="18.0000" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6">
		<pos x="1.0000" y="-12.0000" />
		<goal x="1.0000" y="18.0000" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6">
		<pos x="2.0000" y="-12.0000" />
		<goal x="2.0000" y="18.0000" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6">
		<pos x="-2.0000" y="-11.0000" />
		<goal x="-2.0000" y="19.0000" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6">
		<pos x="-1.0000" y="-11.0000" />
		<goal x="-1.0000" y="19.0000" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6">
		<pos x="0.0000" y="-11.0000" />
		<goal x="0.0000" y="19.0000" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6">
		<pos x="1.0000" y="-11.0000" />
		<goal x="1.0000" y="19.0000" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6">
		<pos x="2.0000" y="-11.0000" />
		<goal x="2.0000" y="19.0000" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6">
		<pos x="-2.0000" y="-10.0000" />
		<goal x="-2.0000" y="20.0000" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6">
		<pos x="-1.0000" y="-10.0000" />
		<goal x="-1.0000" y="20.0000" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6">
		<pos x="0.0000" y="-10.0000" />
		<goal x="0.0000" y="20.0000" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6">
		<pos x="1.0000" y="-10.0000" />
		<goal x="1.0000" y="20.0000" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6">
		<pos x="2.0000" y="-10.0000" />
		<goal x="2.0000" y="20.0000" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6">
		<pos x="-2.0000" y="-9.0000" />
		<goal x="-2.0000" y="21.0000" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6">
		<pos x="-1.0000" y="-9.0000" />
		<goal x="-1.0000" y="21.0000" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6">
		<pos x="0.0000" y="-9.0000" />
		<goal x="0.0000" y="21.0000" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6">
		<pos x="1.0000" y="-9.0000" />
		<goal x="1.0000" y="21.0000" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6">
		<pos x="2.0000" y="-9.0000" />
		<goal x="2.0000" y="21.0000" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6">
		<pos x="-2.0000" y="-8.0000" />
		<goal x="-2.0000" y="22.0000" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6">
		<pos x="-1.0000" y="-8.0000" />
		<goal x="-1.0000" y="22.0000" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6">
		<pos x="0.0000" y="-8.0000" />
		<goal x="0.0000" y="22.0000" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6">
		<pos x="1.0000" y="-8.0000" />
		<goal x="1.0000" y="22.0000" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6">
		<pos x="2.0000" y="-8.0000" />
		<goal x="2.0000" y="22.0000" />
		<Policy id="0" />
	</Agent>
</Agents>
