<?xml version="1.0" encoding="utf-8"?>
<Agents>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6">
		<pos x="5.0000" y="0.0084" />
		<goal x="-5.0000" y="-0.0084" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6">
		<pos x="4.0460" y="2.9376" />
		<goal x="-4.0460" y="-2.9376" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6">
		<pos x="1.5511" y="4.7533" />
		<goal x="-1.5511" y="-4.7533" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6">
		<pos x="-1.5546" y="4.7522" />
		<goal x="1.5546" y="-4.7522" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6">
		<pos x="-4.0410" y="2.9446" />
		<goal x="4.0410" y="-2.9446" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6">
		<pos x="-5.0000" y="0.0007" />
		<goal x="5.0000" y="-0.0007" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6">
		<pos x="-4.0404" y="-2.9453" />
		<goal x="4.0404" y="2.9453" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6">
		<pos x="-1.5544" y="-4.7522" />
		<goal x="1.5544" y="4.7522" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6">
		<pos x="1.5501" y="-4.7537" />
		<goal x="-1.5501" y="4.7537" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6">
		<pos x="4.0468" y="-2.9366" />
		<goal x="-4.0468" y="2.9366" />
		<Policy id="0" />
	</Agent>
</Agents>
