<?xml version="1.0" encoding="utf-8"?>
<Agents>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6" remove_at_goal="true">
		<pos x="-15.0000" y="-2.0000" />
		<goal x="15.0000" y="-2.0000" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6" remove_at_goal="true">
		<pos x="-14.0000" y="-2.0000" />
		<goal x="16.0000" y="-2.0000" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6" remove_at_goal="true">
		<pos x="-13.0000" y="-2.0000" />
		<goal x="17.0000" y="-2.0000" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6" remove_at_goal="true">
		<pos x="-12.0000" y="-2.0000" />
		<goal x="18.0000" y="-2.0000" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6" remove_at_goal="true">
		<pos x="-11.0000" y="-2.0000" />
		<goal x="19.0000" y="-2.0000" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6" remove_at_goal="true">
		<pos x="-10.0000" y="-2.0000" />
		<goal x="20.0000" y="-2.0000" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6" remove_at_goal="true">
		<pos x="-9.0000" y="-2.0000" />
		<goal x="21.0000" y="-2.0000" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6" remove_at_goal="true">
		<pos x="-8.0000" y="-2.0000" />
		<goal x="22.0000" y="-2.0000" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6" remove_at_goal="true">
		<pos x="-15.0000" y="-1.0000" />
		<goal x="15.0000" y="-1.0000" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6" remove_at_goal="true">
		<pos x="-14.0000" y="-1.0000" />
		<goal x="16.0000" y="-1.0000" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6" remove_at_goal="true">
		<pos x="-13.0000" y="-1.0000" />
		<goal x="17.0000" y="-1.0000" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6" remove_at_goal="true">
		<pos x="-12.0000" y="-1.0000" />
		<goal x="18.0000" y="-1.0000" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6" remove_at_goal="true">
		<pos x="-11.0000" y="-1.0000" />
		<goal x="19.0000" y="-1.0000" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6" remove_at_goal="true">
		<pos x="-10.0000" y="-1.0000" />
		<goal x="20.0000" y="-1.0000" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6" remove_at_goal="true">
		<pos x="-9.0000" y="-1.0000" />
		<goal x="21.0000" y="-1.0000" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6" remove_at_goal="true">
		<pos x="-8.0000" y="-1.0000" />
		<goal x="22.0000" y="-1.0000" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6" remove_at_goal="true">
		<pos x="-15.0000" y="0.0000" />
		<goal x="15.0000" y="0.0000" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6" remove_at_goal="true">
		<pos x="-14.0000" y="0.0000" />
		<goal x="16.0000" y="0.0000" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6" remove_at_goal="true">
		<pos x="-13.0000" y="0.0000" />
		<goal x="17.0000" y="0.0000" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6" remove_at_goal="true">
		<pos x="-12.0000" y="0.0000" />
		<goal x="18.0000" y="0.0000" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6" remove_at_goal="true">
		<pos x="-11.0000" y="0.0000" />
		<goal x="19.0000" y="0.0000" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6" remove_at_goal="true">
		<pos x="-10.0000" y="0.0000" />
		<goal x="20.0000" y="0.0000" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6" remove_at_goal="true">
		<pos x="-9.0000" y="0.0000" />
		<goal x="21.0000" y="0.0000" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6" remove_at_goal="true">
		<pos x="-8.0000" y="0.0000" />
		<goal x="22.0000" y="0.0000" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6" remove_at_goal="true">
		<pos x="-15.0000" y="1.0000" />
		<goal x="15.0000" y="1.0000" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6" remove_at_goal="true">
		<pos x="-14.0000" y="1.0000" />
		<goal x="16.0000" y="1.0000" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6" remove_at_goal="true">
		<pos x="-13.0000" y="1.0000" />
		<goal x="17.0000" y="1.0000" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6" remove_at_goal="true">
		<pos x="-12.0000" y="1.0000" />
		<goal x="18.0000" y="1.0000" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6" remove_at_goal="true">
		<pos x="-11.0000" y="1.0000" />
		<goal x="19.0000" y="1.0000" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6" remove_at_goal="true">
		<pos x="-10.0000" y="1.0000" />
		<goal x="20.0000" y="1.0000" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6" remove_at_goal="true">
		<pos x="-9.0000" y="1.0000" />
		<goal x="21.0000" y="1.0000" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6" remove_at_goal="true">
		<pos x="-8.0000" y="1.0000" />
		<goal x="22.0000" y="1.0000" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6" remove_at_goal="true">
		<pos x="-15.0000" y="2.0000" />
		<goal x="15.0000" y="2.0000" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6" remove_at_goal="true">
		<pos x="-14.0000" y="2.0000" />
		<goal x="16.0000" y="2.0000" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6" remove_at_goal="true">
		<pos x="-13.0000" y="2.0000" />
		<goal x="17.0000" y="2.0000" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6" remove_at_goal="true">
		<pos x="-12.0000" y="2.0000" />
		<goal x="18.0000" y="2.0000" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6" remove_at_goal="true">
		<pos x="-11.0000" y="2.0000" />
		<goal x="19.0000" y="2.0000" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6" remove_at_goal="true">
		<pos x="-10.0000" y="2.0000" />
		<goal x="20.0000" y="2.0000" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6" remove_at_goal="true">
		<pos x="-9.0000" y="2.0000" />
		<goal x="21.0000" y="2.0000" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6" remove_at_goal="true">
		<pos x="-8.0000" y="2.0000" />
		<goal x="22.0000" y="2.0000" />
		<Policy id="0" />
	</Agent>
</Agents>
