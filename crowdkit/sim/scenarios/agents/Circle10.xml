<?xml version="1.0" encoding="utf-8"?>
<Agents>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6">
		<pos x="5" y="0" />
		<goal x="-5" y="0" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6">
		<pos x="4.0425" y="2.9425" />
		<goal x="-4.0425" y="-2.9425" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6">
		<pos x="1.5368" y="4.758" />
		<goal x="-1.5368" y="-4.758" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6">
		<pos x="-1.5575" y="4.7512" />
		<goal x="1.5575" y="-4.7512" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6">
		<pos x="-4.0553" y="2.9248" />
		<goal x="4.0553" y="-2.9248" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6">
		<pos x="-5" y="-0.0218" />
		<goal x="5" y="0.0218" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6">
		<pos x="-4.0296" y="-2.9601" />
		<goal x="4.0296" y="2.9601" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6">
		<pos x="-1.516" y="-4.7646" />
		<goal x="1.516" y="4.7646" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6">
		<pos x="1.5783" y="-4.7444" />
		<goal x="-1.5783" y="4.7444" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6">
		<pos x="4.0681" y="-2.907" />
		<goal x="-4.0681" y="2.907" />
		<Policy id="0" />
	</Agent>
</Agents>
